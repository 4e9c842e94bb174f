#include "adf/audit/label_audit.h"

#include <cmath>
#include <limits>
#include <vector>

#include "adf/core/error.h"

namespace adf::audit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ratio(std::size_t num, std::size_t den, double scale = 1.0) {
  return den > 0 ? scale * static_cast<double>(num) / static_cast<double>(den) : kNaN;
}

bool in_frame(double x, double y, int width, int height) {
  return std::isfinite(x) && std::isfinite(y) && x >= 0.0 && y >= 0.0 && x < width && y < height;
}


// Frame-j pixels covered by a foreground piece: every foreground pixel of frame i with a label
// (exact homography flow) marks the 2 x 2 pixels around its target. Pieces scale by at most
// ~1.1 between frames, so neighbouring targets are < 2 px apart and the cover has no holes; its
// outline is dilated by up to one pixel.
std::vector<std::uint8_t> foreground_cover_in_j(const PairLabels& labels) {
  const int w = labels.width, h = labels.height;
  std::vector<std::uint8_t> cover(static_cast<std::size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = labels.flow.index(x, y);
      if (!(labels.foreground[p] >= 0.5f) || !labels.flow.is_valid(x, y)) continue;
      const double tx = x + 0.5 + static_cast<double>(labels.flow.u(x, y));
      const double ty = y + 0.5 + static_cast<double>(labels.flow.v(x, y));
      if (!std::isfinite(tx) || !std::isfinite(ty)) continue;
      const int x0 = static_cast<int>(std::floor(tx - 0.5)), y0 = static_cast<int>(std::floor(ty - 0.5));
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int cx = x0 + dx, cy = y0 + dy;
          if (cx >= 0 && cy >= 0 && cx < w && cy < h) cover[static_cast<std::size_t>(cy) * w + cx] = 1;
        }
    }
  return cover;
}

}  // namespace

const std::array<AblationRow, kNumAblationRows>& ablation_rows() {
  static const std::array<AblationRow, kNumAblationRows> rows = [] {
    std::array<AblationRow, kNumAblationRows> r;
    r[0] = {"no masks", 0};
    r[1 + bake::kNumMasks] = {"all masks", bake::kAllMaskBits};
    for (int k = 0; k < bake::kNumMasks; ++k) {
      const std::string label(bake::kMasks[k].label);
      const std::uint8_t bit = bake::mask_bit(bake::mask_at(k));
      r[1 + k] = {label + " only", bit};
      r[2 + bake::kNumMasks + k] = {"all but " + label, static_cast<std::uint8_t>(bake::kAllMaskBits & ~bit)};
    }
    return r;
  }();
  return rows;
}

const std::array<Detector, kNumDetectors>& detectors() {
  static const std::array<Detector, kNumDetectors> d = [] {
    std::array<Detector, kNumDetectors> r;
    for (int k = 0; k < bake::kNumMasks; ++k) {
      const bake::MaskSpec& spec = bake::kMasks[k];
      std::string name(spec.label);
      if (spec.channel != spec.label) name += " (" + std::string(spec.channel) + ")";
      r[k] = {name, bake::mask_bit(spec.mask)};
    }
    r[bake::kNumMasks] = {"all combined", bake::kAllMaskBits};
    return r;
  }();
  return d;
}

double Detector::threshold(const bake::MaskThresholds& th) const {
  for (int k = 0; k < bake::kNumMasks; ++k)
    if (masks == bake::mask_bit(bake::mask_at(k))) return static_cast<double>(th.value[k]);
  return kNaN;
}

void LabelCounts::add(const LabelCounts& o) {
  valid += o.valid;
  scored += o.scored;
  epe_sum_px += o.epe_sum_px;
  above_1px += o.above_1px;
  above_3px += o.above_3px;
  outliers += o.outliers;
  bad += o.bad;
  visible_both += o.visible_both;
  covered += o.covered;
}

LabelMetrics label_metrics(const LabelCounts& c) {
  LabelMetrics m;
  m.valid_pixels = c.valid;
  m.epe_px = c.scored > 0 ? c.epe_sum_px / static_cast<double>(c.scored) : kNaN;
  m.above_1px_percent = ratio(c.above_1px, c.scored, 100.0);
  m.above_3px_percent = ratio(c.above_3px, c.scored, 100.0);
  m.outlier_percent = ratio(c.outliers, c.scored, 100.0);
  m.bad_percent = ratio(c.bad, c.valid, 100.0);
  m.coverage_percent = ratio(c.covered, c.visible_both, 100.0);
  return m;
}

double DetectionCounts::precision() const { return ratio(caught_bad, caught); }
double DetectionCounts::recall() const { return ratio(caught_bad, bad); }

void DetectionCounts::add(const DetectionCounts& o) {
  candidates += o.candidates;
  bad += o.bad;
  caught += o.caught;
  caught_bad += o.caught_bad;
}

void ForegroundCounts::add(const ForegroundCounts& o) {
  pixels += o.pixels;
  labelled += o.labelled;
  valid += o.valid;
}

void PairAudit::add(const PairAudit& o) {
  pixels += o.pixels;
  dataset.add(o.dataset);
  for (int r = 0; r < kNumAblationRows; ++r) ablation[r].add(o.ablation[r]);
  for (int d = 0; d < kNumDetectors; ++d) detection[d].add(o.detection[d]);
  foreground.add(o.foreground);
  labels_without_surface += o.labels_without_surface;
  stored_valid_mismatches += o.stored_valid_mismatches;
}

PairAudit audit_pair(const PairLabels& labels, const TrueLabels& truth, const bake::MaskThresholds& thresholds) {
  const int w = labels.width, h = labels.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  ADF_CHECK(truth.width == w && truth.height == h, "labels and truth differ in size");
  ADF_CHECK(labels.flow.num_pixels() == n && labels.foreground.size() == n && labels.stored_valid.size() == n,
            "pair labels are incomplete");
  bake::MaskInputs stored;  // a mask the dataset does not store (empty) rejects nothing
  for (int k = 0; k < bake::kNumMasks; ++k) {
    ADF_CHECK(labels.metrics[k].empty() || labels.metrics[k].size() == n, "pair labels are incomplete");
    stored.metrics[k] = labels.metrics[k];
  }
  ADF_CHECK(truth.flow.valid.size() == n && truth.visible_in_j.size() == n, "true labels are incomplete");

  const bake::MaskResult rejected = bake::combine_masks(n, stored, thresholds);
  const std::vector<std::uint8_t> fg_cover_j = foreground_cover_in_j(labels);

  PairAudit a;
  a.pixels = n;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = labels.flow.index(x, y);
      const bool labelled = labels.flow.is_valid(x, y);
      const bool stored_valid = labels.stored_valid[p] >= 0.5f;
      // Every pixel a piece touches (its blended edge too, which the bake always rejects: a mixed
      // pixel has no single flow) is foreground.
      if (labels.foreground[p] > 0.0f) {
        ++a.foreground.pixels;
        a.foreground.labelled += labelled;
        a.foreground.valid += labelled && stored_valid;
        continue;
      }
      // Truth of this background pixel.
      const bool surface = truth.has_surface(p);
      double error_px = kNaN, true_length_px = kNaN;
      bool visible_both = false;
      if (surface) {
        const double tu = truth.flow.u(x, y), tv = truth.flow.v(x, y);
        true_length_px = std::hypot(tu, tv);
        visible_both = truth.visible_in_j[p] != 0;
        if (visible_both) {
          // The true target's pixel must not be under a foreground piece in frame j.
          const int jx = static_cast<int>(std::floor(x + 0.5 + tu)), jy = static_cast<int>(std::floor(y + 0.5 + tv));
          if (jx >= 0 && jy >= 0 && jx < w && jy < h && fg_cover_j[static_cast<std::size_t>(jy) * w + jx])
            visible_both = false;
        }
        if (labelled) error_px = std::hypot(static_cast<double>(labels.flow.u(x, y)) - tu,
                                            static_cast<double>(labels.flow.v(x, y)) - tv);
      }
      const bool bad = !surface || !visible_both || !(error_px <= kBadLabelErrorPx);
      const bool target_in_frame =
          labelled && in_frame(x + 0.5 + static_cast<double>(labels.flow.u(x, y)),
                               y + 0.5 + static_cast<double>(labels.flow.v(x, y)), w, h);
      const std::uint8_t rejected_bits = rejected.rejected[p] & bake::kAllMaskBits;
      if (labelled && !surface) ++a.labels_without_surface;

      auto count = [&](LabelCounts& c, bool valid) {
        if (visible_both) {
          ++c.visible_both;
          c.covered += valid;
        }
        if (!valid) return;
        ++c.valid;
        c.bad += bad;
        if (surface) {
          ++c.scored;
          c.epe_sum_px += error_px;
          c.above_1px += error_px > 1.0;
          c.above_3px += error_px > 3.0;
          c.outliers += error_px > 3.0 && error_px > 0.05 * true_length_px;
        }
      };
      count(a.dataset, labelled && stored_valid);
      for (int r = 0; r < kNumAblationRows; ++r)
        count(a.ablation[r], target_in_frame && (rejected_bits & ablation_rows()[r].masks) == 0);
      const bool all_masks_valid = target_in_frame && rejected_bits == 0;
      a.stored_valid_mismatches += (labelled && stored_valid) != all_masks_valid;

      if (!target_in_frame) continue;
      for (int d = 0; d < kNumDetectors; ++d) {
        DetectionCounts& dc = a.detection[d];
        const bool caught = (rejected_bits & detectors()[d].masks) != 0;
        ++dc.candidates;
        dc.bad += bad;
        dc.caught += caught;
        dc.caught_bad += caught && bad;
      }
    }
  return a;
}

}  // namespace adf::audit
