// audit_pair against the analytic scene: exact labels, constructed failures, the ablation rows
// and foreground handling.
#include "adf/audit/label_audit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "adf/geometry/embree_scene.h"
#include "audit/audit_test_dataset.h"

namespace adf::audit {
namespace {

using test::AnalyticScene;
using test::TestLabels;

TrueLabels analytic_truth_by_embree() {
  const EmbreeScene scene(AnalyticScene::mesh());
  return compute_true_labels(scene, AnalyticScene::camera(), AnalyticScene::camera(), AnalyticScene::cam_from_world_i(),
                             AnalyticScene::cam_from_world_j());
}

PairLabels to_pair_labels(const TestLabels& l) {
  PairLabels p;
  p.width = l.flow.width;
  p.height = l.flow.height;
  p.flow = l.flow;
  p.metric(bake::Mask::kOcc) = l.ao;
  p.metric(bake::Mask::kSsim) = l.m_ssim;
  p.metric(bake::Mask::kConf) = l.m_conf;
  p.metric(bake::Mask::kDc) = l.m_dc;  // no M_mb: a format-1 dataset
  p.foreground = l.foreground;
  p.stored_valid = l.valid();
  return p;
}

// Candidate and visibility counts of the analytic scene (exact labels land where the truth does).
struct SceneCounts {
  std::size_t in_frame = 0, occluded_in_frame = 0, visible = 0;
};
SceneCounts scene_counts() {
  SceneCounts c;
  for (int y = 0; y < AnalyticScene::kHeight; ++y)
    for (int x = 0; x < AnalyticScene::kWidth; ++x) {
      if (!AnalyticScene::truly_in_frame_j(x, y)) continue;
      ++c.in_frame;
      if (AnalyticScene::visible_in_j(x, y))
        ++c.visible;
      else
        ++c.occluded_in_frame;
    }
  return c;
}

int row_index(const char* name) {
  for (int r = 0; r < kNumAblationRows; ++r)
    if (std::string(ablation_rows()[r].name) == name) return r;
  ADD_FAILURE() << "no ablation row " << name;
  return 0;
}

TEST(TrueLabels, EmbreeTruthMatchesTheAnalyticScene) {
  const TrueLabels t = analytic_truth_by_embree();
  std::size_t visible = 0;
  for (int y = 0; y < AnalyticScene::kHeight; ++y)
    for (int x = 0; x < AnalyticScene::kWidth; ++x) {
      const std::size_t p = t.flow.index(x, y);
      ASSERT_TRUE(t.has_surface(p));
      // 1e-4 relative: float32 t_ray of depths 3 and 5.
      EXPECT_NEAR(t.depth_z[p], AnalyticScene::point(x, y).z(), 5e-4);
      const Eigen::Vector2d f = AnalyticScene::flow(x, y);
      // 1e-3 px: the float32 hit depth (relative error ~1e-7) moves a 5 px flow by far less.
      EXPECT_NEAR(t.flow.u(x, y), f.x(), 1e-3);
      EXPECT_NEAR(t.flow.v(x, y), f.y(), 1e-3);
      EXPECT_EQ(t.visible_in_j[p] != 0, AnalyticScene::visible_in_j(x, y)) << x << "," << y;
      visible += t.visible_in_j[p];
    }
  const SceneCounts c = scene_counts();
  EXPECT_EQ(visible, c.visible);
  EXPECT_GT(c.occluded_in_frame, 20u) << "the scene must have a disocclusion for the tests to bite";
}

TEST(LabelAudit, ExactLabelsHaveNoError) {
  const TrueLabels truth = analytic_truth_by_embree();
  const PairAudit a = audit_pair(to_pair_labels(test::exact_labels()), truth, {});
  const SceneCounts c = scene_counts();
  const LabelMetrics m = label_metrics(a.dataset);
  EXPECT_EQ(m.valid_pixels, c.visible);
  EXPECT_LT(m.epe_px, 1e-3);  // 1e-3 px: float32 label storage and float32 ray-cast depth
  EXPECT_EQ(a.dataset.above_1px, 0u);
  EXPECT_EQ(a.dataset.bad, 0u);
  EXPECT_DOUBLE_EQ(m.coverage_percent, 100.0);
  EXPECT_EQ(a.stored_valid_mismatches, 0u);
  EXPECT_EQ(a.labels_without_surface, 0u);
  // AO equals the true occlusion: it catches exactly the bad labels.
  const DetectionCounts& ao = a.detection[0];
  EXPECT_EQ(ao.candidates, c.in_frame);
  EXPECT_EQ(ao.bad, c.occluded_in_frame);
  EXPECT_DOUBLE_EQ(ao.precision(), 1.0);
  EXPECT_DOUBLE_EQ(ao.recall(), 1.0);
  EXPECT_TRUE(std::isnan(a.detection[1].precision())) << "M_ssim rejects nothing";
  EXPECT_DOUBLE_EQ(a.detection[1].recall(), 0.0);
}

// Corrupts a known 8 x 8 wall region by 5 px (bad), lets M_ssim reject its left half and a
// 4 x 4 patch of good labels, and checks every count.
struct CorruptedCase {
  static constexpr int kRectX0 = 6, kRectX1 = 14, kRectY0 = 36, kRectY1 = 44;  // 64 px, bad
  static constexpr int kCaughtX1 = 10;                                        // 32 of them caught
  static constexpr int kGoodX0 = 50, kGoodX1 = 54, kGoodY0 = 4, kGoodY1 = 8;  // 16 good px caught
  TestLabels labels = test::exact_labels();
  CorruptedCase() {
    for (int y = kRectY0; y < kRectY1; ++y)
      for (int x = kRectX0; x < kRectX1; ++x) {
        labels.flow.set(x, y, labels.flow.u(x, y) + 5.0f, labels.flow.v(x, y));
        if (x < kCaughtX1) labels.m_ssim[labels.index(x, y)] = 1.0f;
      }
    for (int y = kGoodY0; y < kGoodY1; ++y)
      for (int x = kGoodX0; x < kGoodX1; ++x) labels.m_ssim[labels.index(x, y)] = 0.5f;
  }
};

TEST(LabelAudit, MaskPrecisionAndRecallOnConstructedFailures) {
  const CorruptedCase k;
  for (int y = CorruptedCase::kRectY0; y < CorruptedCase::kRectY1; ++y)
    for (int x = CorruptedCase::kRectX0; x < CorruptedCase::kRectX1; ++x)
      ASSERT_TRUE(AnalyticScene::visible_in_j(x, y)) << "the corrupted region must be good before corruption";
  const PairAudit a = audit_pair(to_pair_labels(k.labels), analytic_truth_by_embree(), {});
  const double occ = static_cast<double>(scene_counts().occluded_in_frame);
  const double bad = occ + 64.0;
  const DetectionCounts& ao = a.detection[0];
  EXPECT_EQ(ao.bad, scene_counts().occluded_in_frame + 64);
  EXPECT_DOUBLE_EQ(ao.precision(), 1.0);
  EXPECT_DOUBLE_EQ(ao.recall(), occ / bad);
  const DetectionCounts& ssim = a.detection[1];
  EXPECT_EQ(ssim.caught, 48u);
  EXPECT_EQ(ssim.caught_bad, 32u);
  EXPECT_DOUBLE_EQ(ssim.precision(), 32.0 / 48.0);
  EXPECT_DOUBLE_EQ(ssim.recall(), 32.0 / bad);
  EXPECT_EQ(a.detection[2].caught, 0u);
  EXPECT_EQ(a.detection[3].caught, 0u);
  EXPECT_EQ(a.detection[4].caught, 0u);  // no M_mb channel (a format-1 dataset): the test is left out
  const DetectionCounts& all = a.detection[kNumDetectors - 1];
  EXPECT_DOUBLE_EQ(all.precision(), (occ + 32.0) / (occ + 48.0));
  EXPECT_DOUBLE_EQ(all.recall(), (occ + 32.0) / bad);
}

TEST(LabelAudit, AblationRows) {
  const CorruptedCase k;
  const PairAudit a = audit_pair(to_pair_labels(k.labels), analytic_truth_by_embree(), {});
  const SceneCounts c = scene_counts();
  auto row = [&](const char* name) { return a.ablation[row_index(name)]; };
  EXPECT_EQ(row("no masks").valid, c.in_frame);
  EXPECT_EQ(row("no masks").bad, c.occluded_in_frame + 64);
  EXPECT_EQ(row("M_occ only").valid, c.visible);
  EXPECT_EQ(row("M_occ only").bad, 64u);
  EXPECT_EQ(row("M_occ only").above_3px, 64u);
  EXPECT_EQ(row("M_occ only").covered, c.visible);
  // 1e-3 px: the corrupted labels err by 5 px, the rest by float32 rounding only.
  EXPECT_NEAR(label_metrics(row("M_occ only")).epe_px, 64.0 * 5.0 / static_cast<double>(c.visible), 1e-3);
  EXPECT_EQ(row("M_ssim only").valid, c.in_frame - 48);
  EXPECT_EQ(row("M_ssim only").bad, c.occluded_in_frame + 32);
  EXPECT_EQ(row("all masks").valid, c.visible - 48);
  EXPECT_EQ(row("all masks").bad, 32u);
  EXPECT_DOUBLE_EQ(label_metrics(row("all masks")).coverage_percent,
                   100.0 * static_cast<double>(c.visible - 48) / static_cast<double>(c.visible));
  EXPECT_EQ(row("all but M_occ").valid, row("M_ssim only").valid);
  EXPECT_EQ(row("all but M_ssim").valid, row("M_occ only").valid);
  EXPECT_EQ(row("all but M_conf").valid, row("all masks").valid);
  EXPECT_EQ(row("M_conf only").valid, c.in_frame);
  // The stored validity is the bake's all-masks decision.
  EXPECT_EQ(a.dataset.valid, row("all masks").valid);
  EXPECT_EQ(a.stored_valid_mismatches, 0u);
}

// A format-2 dataset's M_mb channel: M_mb flags the corrupted rectangle's right half (the 32 bad
// labels M_ssim misses) and 16 good labels elsewhere; with every mask the region is gone.
TEST(LabelAudit, MotionBoundaryMaskTakesPartInEveryTable) {
  const CorruptedCase k;
  PairLabels labels = to_pair_labels(k.labels);
  std::vector<float>& m_mb = labels.metric(bake::Mask::kMb);
  m_mb.assign(labels.foreground.size(), 0.5f);
  for (int y = CorruptedCase::kRectY0; y < CorruptedCase::kRectY1; ++y)
    for (int x = CorruptedCase::kCaughtX1; x < CorruptedCase::kRectX1; ++x)
      m_mb[k.labels.index(x, y)] = 4.0f;
  for (int y = 20; y < 24; ++y)
    for (int x = 50; x < 54; ++x) {
      ASSERT_TRUE(AnalyticScene::visible_in_j(x, y));
      m_mb[k.labels.index(x, y)] = 4.0f;
    }
  const PairAudit a = audit_pair(labels, analytic_truth_by_embree(), {});
  const SceneCounts c = scene_counts();
  auto row = [&](const char* name) { return a.ablation[row_index(name)]; };
  EXPECT_EQ(row("M_mb only").valid, c.in_frame - 48);
  EXPECT_EQ(row("M_mb only").bad, c.occluded_in_frame + 32);
  EXPECT_EQ(row("all masks").valid, c.visible - 48 - 48);
  EXPECT_EQ(row("all masks").bad, 0u);
  EXPECT_EQ(row("all but M_mb").bad, 32u);
  const DetectionCounts& mb = a.detection[4];
  EXPECT_EQ(detectors()[4].name, "M_mb");
  EXPECT_EQ(mb.caught, 48u);
  EXPECT_EQ(mb.caught_bad, 32u);
}

// The rows and detectors come from the mask table; their names are audit.json's keys, which
// scripts read, so they stay what docs/audit.md lists.
TEST(LabelAudit, RowAndDetectorNamesFollowTheMaskTable) {
  std::vector<std::string> rows, dets;
  for (const AblationRow& r : ablation_rows()) rows.push_back(r.name);
  for (const Detector& d : detectors()) dets.push_back(d.name);
  EXPECT_EQ(rows, (std::vector<std::string>{"no masks", "M_occ only", "M_ssim only", "M_conf only", "M_dc only",
                                            "M_mb only", "all masks", "all but M_occ", "all but M_ssim",
                                            "all but M_conf", "all but M_dc", "all but M_mb"}));
  EXPECT_EQ(dets, (std::vector<std::string>{"M_occ (AO)", "M_ssim", "M_conf", "M_dc", "M_mb", "all combined"}));
  bake::MaskThresholds th;
  th[bake::Mask::kDc] = 0.02f;
  EXPECT_EQ(detectors()[3].threshold(th), static_cast<double>(0.02f));
  EXPECT_TRUE(std::isnan(detectors()[bake::kNumMasks].threshold(th)));
}

TEST(LabelAudit, ForegroundIsCountedApartAndHidesTheBackgroundInFrameJ) {
  const PairAudit before = audit_pair(to_pair_labels(test::exact_labels()), analytic_truth_by_embree(), {});
  TestLabels l = test::exact_labels();
  // An 8 x 8 piece moving by (6, 1) px: wrong for the wall, exact for the piece.
  for (int y = 36; y < 44; ++y)
    for (int x = 44; x < 52; ++x) {
      l.foreground[l.index(x, y)] = 1.0f;
      l.ao[l.index(x, y)] = 0.0f;
      l.flow.set(x, y, 6.0f, 1.0f);
    }
  const PairAudit a = audit_pair(to_pair_labels(l), analytic_truth_by_embree(), {});
  EXPECT_EQ(a.foreground.pixels, 64u);
  EXPECT_EQ(a.foreground.labelled, 64u);
  EXPECT_EQ(a.foreground.valid, 64u);
  EXPECT_LT(label_metrics(a.dataset).epe_px, 1e-3);  // 1e-3 px: as for the exact labels
  EXPECT_EQ(a.dataset.above_1px, 0u);
  // Background labels whose target the piece covers in frame j are now bad (AO was not raised).
  const std::size_t newly_bad = a.ablation[0].bad - before.ablation[0].bad;
  EXPECT_GT(newly_bad, 0u);
  EXPECT_LE(newly_bad, 81u);  // at most the 9 x 9 dilated cover of the piece in frame j
}

TEST(LabelAudit, BlendedPieceEdgesCountAsForeground) {
  // The bake rejects pixels a piece only partly covers (0 < alpha < 0.5) without raising a
  // mask; counted as background they would show up as stored-vs-recomputed mismatches.
  TestLabels l = test::exact_labels();
  std::vector<float> valid = l.valid();
  for (int x = 10; x < 20; ++x) {
    l.foreground[l.index(x, 5)] = 0.25f;
    valid[l.index(x, 5)] = 0.0f;
  }
  PairLabels labels = to_pair_labels(l);
  labels.stored_valid = valid;
  const PairAudit a = audit_pair(labels, analytic_truth_by_embree(), {});
  EXPECT_EQ(a.foreground.pixels, 10u);
  EXPECT_EQ(a.foreground.valid, 0u);
  EXPECT_EQ(a.stored_valid_mismatches, 0u);
}

}  // namespace
}  // namespace adf::audit
