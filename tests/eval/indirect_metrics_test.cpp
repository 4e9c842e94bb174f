#include "adf/eval/indirect_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "adf/bake/flow_io.h"
#include "adf/core/error.h"
#include "adf/core/random.h"
#include "adf/eval/indirect_evaluation.h"
#include "support/test_support.h"

namespace adf::eval {
namespace {

using bake::FlowField;
namespace fs = std::filesystem;

constexpr int kW = 48, kH = 40;
constexpr int kShiftX = 3, kShiftY = 2;  // frame i's pixel (x, y) is frame j's (x + 3, y + 2)

// A smooth-plus-noise texture (seeded) and the same scene shifted by (3, 2) px; the strip that
// enters frame j from the left/top is fresh texture.
struct ShiftedPair {
  Image8 frame_i{kW, kH}, frame_j{kW, kH};
};

ShiftedPair shifted_pair() {
  Pcg32 rng(7);
  Image8 world(kW + kShiftX, kH + kShiftY);
  for (int y = 0; y < world.height; ++y)
    for (int x = 0; x < world.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double smooth = 127.5 + 80.0 * std::sin(0.4 * x + 0.9 * c) * std::cos(0.3 * y);
        world.pixel(x, y)[c] = static_cast<std::uint8_t>(std::clamp(smooth + 40.0 * (rng.next_double() - 0.5), 0.0, 255.0));
      }
  ShiftedPair pair;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        pair.frame_i.pixel(x, y)[c] = world.pixel(x + kShiftX, y + kShiftY)[c];
        pair.frame_j.pixel(x, y)[c] = world.pixel(x, y)[c];
      }
  // frame_j(x + 3, y + 2) = world(x + 3, y + 2) = frame_i(x, y)
  return pair;
}

FlowField constant_flow(float u, float v) {
  FlowField f(kW, kH, false);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) f.set(x, y, u, v);
  return f;
}

TEST(IndirectMetrics, ExactFlowGivesNearZeroLossesAndAWrongFlowDoesNot) {
  const ShiftedPair pair = shifted_pair();
  const IndirectMetrics exact = indirect_metrics_from_sums(
      indirect_sums(pair.frame_i, pair.frame_j, constant_flow(kShiftX, kShiftY)));
  // Kept: the targets inside frame j, x + 3 < W and y + 2 < H.
  EXPECT_EQ(exact.pixels, static_cast<std::size_t>((kW - kShiftX) * (kH - kShiftY)));
  // 1e-4 / 1e-3: integer flow samples exact pixels; float32 SSIM statistics of equal windows
  EXPECT_LT(exact.s_loss, 1e-4);
  EXPECT_LT(exact.p_loss_255, 1e-3);

  const IndirectMetrics zero = indirect_metrics_from_sums(indirect_sums(pair.frame_i, pair.frame_j, constant_flow(0, 0)));
  const IndirectMetrics off = indirect_metrics_from_sums(
      indirect_sums(pair.frame_i, pair.frame_j, constant_flow(kShiftX + 1.5f, kShiftY - 1.0f)));
  for (const IndirectMetrics& wrong : {zero, off}) {
    // the texture's noise alone (+-20 levels) makes a wrong sample differ by several levels
    EXPECT_GT(wrong.p_loss_255, 5.0);
    EXPECT_GT(wrong.s_loss, 0.1);
  }
}

TEST(IndirectMetrics, OcclusionMaskExcludesPixels) {
  const ShiftedPair pair = shifted_pair();
  // Exact on the left half, wrong (zero flow) on the right half, which the mask occludes.
  FlowField flow = constant_flow(kShiftX, kShiftY);
  std::vector<std::uint8_t> occluded(static_cast<std::size_t>(kW) * kH, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = kW / 2; x < kW; ++x) {
      flow.set(x, y, 0.0f, 0.0f);
      occluded[flow.index(x, y)] = 1;
    }
  const IndirectMetrics masked = indirect_metrics_from_sums(indirect_sums(pair.frame_i, pair.frame_j, flow, occluded));
  const IndirectMetrics unmasked = indirect_metrics_from_sums(indirect_sums(pair.frame_i, pair.frame_j, flow));
  EXPECT_EQ(masked.pixels, static_cast<std::size_t>((kW / 2) * (kH - kShiftY)));
  EXPECT_LT(masked.p_loss_255, 1e-3);  // 1e-3: the kept pixels are sampled exactly
  // SSIM windows (radius 5) of the kept pixels next to the occluded half see wrong samples:
  // small but not zero
  EXPECT_LT(masked.s_loss, 0.1);
  EXPECT_GT(unmasked.p_loss_255, 2.0);
  EXPECT_GT(unmasked.s_loss, 2.0 * masked.s_loss);
}

TEST(IndirectMetrics, SizeMismatchesAreInputErrors) {
  const ShiftedPair pair = shifted_pair();
  EXPECT_THROW(indirect_sums(pair.frame_i, Image8(kW, kH + 1), constant_flow(0, 0)), InputError);
  EXPECT_THROW(indirect_sums(pair.frame_i, pair.frame_j, FlowField(kW - 1, kH, false)), InputError);
  const std::vector<std::uint8_t> short_mask(10, 0);
  EXPECT_THROW(indirect_sums(pair.frame_i, pair.frame_j, constant_flow(0, 0), short_mask), InputError);
}

std::string input_error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

TEST(IndirectEvaluation, FoldersInTheKittiLayout) {
  const fs::path dir = test::temp_dir("eval_indirect");
  fs::create_directories(dir / "pred");
  fs::create_directories(dir / "frames");
  fs::create_directories(dir / "occ");
  const ShiftedPair pair = shifted_pair();
  for (const std::string id : {"000000", "000001"}) {
    write_png(dir / "frames" / (id + "_10.png"), pair.frame_i);
    write_png(dir / "frames" / (id + "_11.png"), pair.frame_j);
  }
  bake::write_flow_flo(dir / "pred" / "000000_10.flo", constant_flow(kShiftX, kShiftY));  // exact
  bake::write_flow_kitti_png(dir / "pred" / "000001_10.png", constant_flow(0, 0));       // wrong

  const IndirectEvaluation ev = evaluate_indirect_dirs(dir / "pred", dir / "frames");
  ASSERT_EQ(ev.files.size(), 2u);
  EXPECT_LT(ev.files[0].metrics.p_loss_255, 1e-3);  // 1e-3: exact integer flow
  EXPECT_GT(ev.files[1].metrics.p_loss_255, 5.0);   // as in the in-memory test
  const double n0 = static_cast<double>(ev.files[0].sums.pixels), n1 = static_cast<double>(ev.files[1].sums.pixels);
  // 1e-9: the same sums, divided in another order
  EXPECT_NEAR(ev.overall.p_loss_255,
              (ev.files[0].sums.p_loss_sum + ev.files[1].sums.p_loss_sum) / (n0 + n1), 1e-9);
  EXPECT_NEAR(ev.mean_file_p_loss_255, 0.5 * (ev.files[0].metrics.p_loss_255 + ev.files[1].metrics.p_loss_255), 1e-9);
  EXPECT_NE(format_indirect_table(ev).find("000001_10"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(indirect_evaluation_json(ev));
  EXPECT_EQ(j["kind"], "indirect");
  EXPECT_EQ(j["files"].size(), 2u);

  // A white occlusion mask for pair 000001 (named by id) and a half mask for 000000_10.
  Image8 all_occluded(kW, kH);
  for (auto& b : all_occluded.rgb) b = 255;
  write_png(dir / "occ" / "000001.png", all_occluded);
  Image8 right_half(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = kW / 2; x < kW; ++x) right_half.pixel(x, y)[1] = 200;
  write_png(dir / "occ" / "000000_10.png", right_half);
  const IndirectEvaluation masked = evaluate_indirect_dirs(dir / "pred", dir / "frames", dir / "occ");
  EXPECT_EQ(masked.files[0].metrics.pixels, static_cast<std::size_t>((kW / 2) * (kH - kShiftY)));
  EXPECT_EQ(masked.files[1].metrics.pixels, 0u);
  EXPECT_TRUE(std::isnan(masked.files[1].metrics.s_loss));
  // The pair without kept pixels is left out of the per-pair mean.
  EXPECT_NEAR(masked.mean_file_p_loss_255, masked.files[0].metrics.p_loss_255, 1e-12);  // 1e-12: one term

  fs::remove(dir / "occ" / "000001.png");
  std::string msg = input_error_message([&] { evaluate_indirect_dirs(dir / "pred", dir / "frames", dir / "occ"); });
  EXPECT_NE(msg.find("000001.png"), std::string::npos) << msg;
  fs::remove(dir / "frames" / "000001_11.png");
  msg = input_error_message([&] { evaluate_indirect_dirs(dir / "pred", dir / "frames"); });
  EXPECT_NE(msg.find("000001_11.png"), std::string::npos) << msg;
  write_png(dir / "frames" / "000001_11.png", Image8(kW + 2, kH));
  msg = input_error_message([&] { evaluate_indirect_dirs(dir / "pred", dir / "frames"); });
  EXPECT_NE(msg.find("000001_11.png"), std::string::npos) << msg;
}

}  // namespace
}  // namespace adf::eval
