#include "adf/bake/foreground.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>

#include "adf/core/error.h"

namespace adf::bake {
namespace {

constexpr int kW = 96, kH = 72;

Image8 gradient_texture(int w, int h) {
  Image8 image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = image.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(2 * x % 256);
      p[1] = static_cast<std::uint8_t>(3 * y % 256);
      p[2] = 128;
    }
  return image;
}

TEST(Foreground, DeterministicBySeed) {
  const Image8 texture = gradient_texture(200, 150);
  Pcg32 a(42), b(42), c(43);
  const Foreground fa = make_foreground(a, kW, kH, texture);
  const Foreground fb = make_foreground(b, kW, kH, texture);
  const Foreground fc = make_foreground(c, kW, kH, texture);
  EXPECT_EQ(fa.polygon, fb.polygon);
  EXPECT_EQ(fa.j_from_i, fb.j_from_i);
  EXPECT_EQ(fa.texture.rgb, fb.texture.rgb);
  EXPECT_EQ(fa.tau, fb.tau);
  EXPECT_NE(fa.polygon, fc.polygon);
  EXPECT_NE(fa.j_from_i, fc.j_from_i);
  const ForegroundCoverage ca = rasterize_foreground(fa), cb = rasterize_foreground(fb);
  EXPECT_EQ(ca.alpha_i, cb.alpha_i);
  EXPECT_EQ(ca.alpha_j, cb.alpha_j);
}

TEST(Foreground, ParametersStayInTheirDocumentedRanges) {
  const Image8 texture = gradient_texture(50, 40);  // smaller than some pieces: wraps
  const ForegroundOptions options;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    Pcg32 rng(seed);
    const Foreground fg = make_foreground(rng, kW, kH, texture, options);
    EXPECT_GE(fg.tau, 1.0 / options.max_scale - 1e-12);
    EXPECT_LE(fg.tau, 1.0 / options.min_scale + 1e-12);
    // The centre moves by the translation only (the perspective term vanishes there).
    const Eigen::Vector2d moved = fg.map_to_j(fg.centre) - fg.centre;
    EXPECT_LE(moved.cwiseAbs().maxCoeff(), options.max_translation_frac * kH + 1e-9);
    for (const auto& p : fg.polygon) {
      const double w = (fg.j_from_i * p.homogeneous()).z();
      EXPECT_GE(w, 1.0 - 2.0 * options.max_perspective - 1e-9);
      EXPECT_LE(w, 1.0 + 2.0 * options.max_perspective + 1e-9);
      EXPECT_LT((fg.map_to_i(fg.map_to_j(p)) - p).norm(), 1e-9);  // inverse mapping, double
    }
    EXPECT_GE(fg.centre.x(), options.centre_margin_frac * kW);
    EXPECT_LE(fg.centre.x(), (1.0 - options.centre_margin_frac) * kW);
  }
}

TEST(Foreground, FlowIsTheHomographyAndOccludedBackgroundIsInvalid) {
  const Image8 texture = gradient_texture(200, 150);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Pcg32 rng(seed);
    const Foreground fg = make_foreground(rng, kW, kH, texture);
    const ForegroundCoverage cov = rasterize_foreground(fg);
    FlowField flow(kW, kH, true);  // static background: zero flow, all valid
    std::vector<float> tau(flow.num_pixels(), 1.0f);
    apply_foreground_flow(fg, cov, flow, tau);
    int covered = 0, occluded = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const std::size_t k = flow.index(x, y);
        const float ai = cov.alpha_i[k], aj = cov.alpha_j[k];
        if (ai >= 0.5f) {
          ++covered;
          const Eigen::Vector3d c(x + 0.5, y + 0.5, 1.0);
          const Eigen::Vector2d expected = (fg.j_from_i * c).hnormalized() - c.head<2>();
          EXPECT_NEAR(flow.u(x, y), expected.x(), 1e-4);  // 1e-4 px: float32 flow storage
          EXPECT_NEAR(flow.v(x, y), expected.y(), 1e-4);
          EXPECT_FLOAT_EQ(tau[k], static_cast<float>(fg.tau));
          const Eigen::Vector2d t = (fg.j_from_i * c).hnormalized();
          const bool in_frame = t.x() >= 0 && t.x() < kW && t.y() >= 0 && t.y() < kH;
          EXPECT_EQ(flow.is_valid(x, y), ai == 1.0f && in_frame);
        } else if (ai > 0.0f) {
          EXPECT_FALSE(flow.is_valid(x, y));  // mixed edge pixel
          EXPECT_EQ(flow.u(x, y), 0.0f);
        } else {
          EXPECT_EQ(flow.u(x, y), 0.0f);
          EXPECT_EQ(tau[k], 1.0f);
          // Zero background flow: the target is the same pixel in frame j.
          EXPECT_EQ(flow.is_valid(x, y), aj == 0.0f) << x << "," << y;
          occluded += aj > 0.0f;
        }
      }
    EXPECT_GT(covered, 100);
    EXPECT_GT(occluded, 0);  // the piece moves, so it uncovers and covers background
  }
}

TEST(Foreground, CompositeCarriesTheTextureAlongTheHomography) {
  const Image8 texture = gradient_texture(120, 85);  // 2x and 3y stay below 256: no wrap-around
  Pcg32 rng(5);
  const Foreground fg = make_foreground(rng, kW, kH, texture);
  const ForegroundCoverage cov = rasterize_foreground(fg);
  Image8 frame_i(kW, kH), frame_j(kW, kH);
  for (auto& v : frame_i.rgb) v = 7;
  for (auto& v : frame_j.rgb) v = 9;
  composite_foreground(fg, cov, frame_i, frame_j);
  int checked = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t k = static_cast<std::size_t>(y) * kW + x;
      if (cov.alpha_i[k] == 0.0f) {
        EXPECT_EQ(frame_i.pixel(x, y)[2], 7);
      }
      if (cov.alpha_j[k] == 0.0f) {
        EXPECT_EQ(frame_j.pixel(x, y)[2], 9);
      }
      if (cov.alpha_j[k] == 1.0f) {
        EXPECT_EQ(frame_j.pixel(x, y)[2], 128);
      }
      if (cov.alpha_i[k] != 1.0f) continue;
      // Frame j at the (nearest pixel of the) target shows what frame i shows here: the
      // gradient changes by at most 3 levels a pixel, the target is within 0.71 px of a centre
      // and the texture sampling in j is bilinear, so 2 levels of each gradient step suffice.
      const Eigen::Vector2d t = fg.map_to_j({x + 0.5, y + 0.5});
      const int tx = static_cast<int>(std::floor(t.x())), ty = static_cast<int>(std::floor(t.y()));
      if (tx < 0 || tx >= kW || ty < 0 || ty >= kH || cov.alpha_j[static_cast<std::size_t>(ty) * kW + tx] != 1.0f) continue;
      for (int c = 0; c < 2; ++c) {
        const int di = frame_i.pixel(x, y)[c], dj = frame_j.pixel(tx, ty)[c];
        EXPECT_LE(std::abs(di - dj), 2 * (c == 0 ? 2 : 3) + 1) << x << "," << y;
      }
      ++checked;
    }
  EXPECT_GT(checked, 100);
}

TEST(Foreground, OptionsAreChecked) {
  ForegroundOptions options;
  options.max_perspective = 0.7;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.min_scale = 2.0;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.shape.min_segments = 2;
  EXPECT_THROW(options.check(), InputError);
  EXPECT_NO_THROW(ForegroundOptions{}.check());
}

}  // namespace
}  // namespace adf::bake
