#include "adf/validate/validation_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "support/test_support.h"

namespace adf::validate {
namespace {

ValidationMetrics some_metrics(double base) {
  ValidationMetrics m;
  m.warp_error = base + 0.125, m.warp_error_zero_flow = 3 * base, m.warp_error_classical = base;
  m.ssim_error = 0.01 * base, m.ssim_error_zero_flow = 0.3, m.ssim_error_classical = 0.011 * base;
  m.warp_error_ratio = m.warp_error / m.warp_error_classical;
  m.label_vs_classical_median_px = 0.1 / 3.0;
  m.consistent_fraction = 0.875;
  m.motion_median_px = 7.5, m.motion_p10_px = 2.25, m.motion_p90_px = 19.0;
  m.psnr = 31.0 + 1.0 / 7.0;
  m.valid_fraction = 0.8, m.evaluated_fraction = 0.79;
  m.pixels = 1000, m.valid = 800, m.evaluated = 790;
  return m;
}

void expect_same(const ValidationMetrics& a, const ValidationMetrics& b) {
  const auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  EXPECT_TRUE(same(a.warp_error, b.warp_error));
  EXPECT_TRUE(same(a.warp_error_zero_flow, b.warp_error_zero_flow));
  EXPECT_TRUE(same(a.warp_error_classical, b.warp_error_classical));
  EXPECT_TRUE(same(a.warp_error_ratio, b.warp_error_ratio));
  EXPECT_TRUE(same(a.ssim_error, b.ssim_error));
  EXPECT_TRUE(same(a.ssim_error_zero_flow, b.ssim_error_zero_flow));
  EXPECT_TRUE(same(a.ssim_error_classical, b.ssim_error_classical));
  EXPECT_TRUE(same(a.label_vs_classical_median_px, b.label_vs_classical_median_px));
  EXPECT_TRUE(same(a.consistent_fraction, b.consistent_fraction));
  EXPECT_TRUE(same(a.motion_median_px, b.motion_median_px));
  EXPECT_TRUE(same(a.motion_p10_px, b.motion_p10_px));
  EXPECT_TRUE(same(a.motion_p90_px, b.motion_p90_px));
  EXPECT_TRUE(same(a.psnr, b.psnr));
  EXPECT_TRUE(same(a.valid_fraction, b.valid_fraction));
  EXPECT_TRUE(same(a.evaluated_fraction, b.evaluated_fraction));
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_EQ(a.evaluated, b.evaluated);
}

TEST(ValidationIo, JsonRoundTripKeepsEveryFigure) {
  ValidationReport r;
  r.model = "/models/fox";
  r.scene = "/data/fox";
  r.renderer = "hybrid";
  r.mlp_precision = "bf16";
  r.options.bake.thresholds[bake::Mask::kSsim] = 0.15f;
  r.options.classical.fb_alpha = 0.02;
  r.seconds = 12.5;
  r.overall = some_metrics(4.0);
  for (int k = 0; k < 2; ++k) {
    PairValidation p;
    p.index = k, p.view_i = 3 + 16 * k, p.view_j = 4 + 16 * k;
    p.name_i = "images/" + std::to_string(p.view_i) + ".jpg", p.name_j = "images/" + std::to_string(p.view_j) + ".jpg";
    p.photo_i = "/data/fox/" + p.name_i, p.photo_j = "/data/fox/" + p.name_j;
    p.consecutive = k == 1;
    p.estimated_motion_px = 7.25 + k;
    p.baseline = 0.1 * (k + 1);
    p.width = 270, p.height = 480;
    p.metrics = some_metrics(3.0 + k);
    r.pairs.push_back(p);
  }
  // A pair without evaluated pixels: its means are NaN, stored as null, read back as NaN.
  r.pairs[1].metrics.warp_error = std::numeric_limits<double>::quiet_NaN();
  r.pairs[1].metrics.label_vs_classical_median_px = std::numeric_limits<double>::quiet_NaN();

  const auto dir = test::temp_dir("validation_io");
  write_text_atomically(validation_json_path(dir), validation_json_text(r));
  const nlohmann::json j = nlohmann::json::parse(read_text_file(validation_json_path(dir)));
  // The names scripts rely on.
  for (const char* key : {"warp_error", "warp_error_zero_flow", "warp_error_classical", "ssim_error",
                          "ssim_error_classical", "label_vs_classical_median_px", "psnr", "valid_fraction"}) {
    EXPECT_TRUE(j.at("overall").contains(key)) << key;
    EXPECT_TRUE(j.at("pairs").at(0).contains(key)) << key;
  }
  EXPECT_TRUE(j.contains("thresholds"));
  EXPECT_EQ(j.at("model"), "/models/fox");
  EXPECT_TRUE(j.at("pairs").at(1).at("warp_error").is_null());

  const ValidationReport back = read_validation(validation_json_path(dir));
  EXPECT_EQ(back.model, r.model);
  EXPECT_EQ(back.scene, r.scene);
  EXPECT_EQ(back.renderer, r.renderer);
  EXPECT_EQ(back.options.bake.thresholds[bake::Mask::kSsim], 0.15f);
  EXPECT_EQ(back.options.classical.fb_alpha, 0.02);
  expect_same(back.overall, r.overall);
  ASSERT_EQ(back.pairs.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    expect_same(back.pairs[k].metrics, r.pairs[k].metrics);
    EXPECT_EQ(back.pairs[k].name_i, r.pairs[k].name_i);
    EXPECT_EQ(back.pairs[k].photo_j, r.pairs[k].photo_j);
    EXPECT_EQ(back.pairs[k].consecutive, r.pairs[k].consecutive);
    EXPECT_EQ(back.pairs[k].estimated_motion_px, r.pairs[k].estimated_motion_px);
    EXPECT_EQ(back.pairs[k].baseline, r.pairs[k].baseline);
  }
}

TEST(ValidationIo, MalformedFilesAreErrorsNamingTheFile) {
  const auto dir = test::temp_dir("validation_io_bad");
  const auto path = validation_json_path(dir);
  write_text_atomically(path, "{\"format\": {\"name\": \"adf-validation\", \"version\": 1}}");
  try {
    read_validation(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  write_text_atomically(path, "not json");
  EXPECT_THROW(read_validation(path), InputError);
  write_text_atomically(path, "{\"format\": {\"name\": \"adf-flow-dataset\", \"version\": 1}}");
  EXPECT_THROW(read_validation(path), InputError);
}

}  // namespace
}  // namespace adf::validate
