#include "adf/validate/classical_flow.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "adf/core/error.h"

namespace adf::validate {
namespace {

// A band-limited texture defined everywhere, so a shifted copy is exact at any sub-pixel offset.
double texture(double x, double y, int c) {
  return 0.5 + 0.15 * std::sin(0.31 * x + 0.17 * y + c) + 0.12 * std::sin(0.07 * x - 0.23 * y + 2.0 * c) +
         0.1 * std::sin(0.53 * x * 0.9 + 0.41 * y + 1.0) * std::cos(0.13 * y - 0.29 * x);
}

ImageF textured(int w, int h, double dx, double dy) {
  ImageF img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = static_cast<float>(texture(x + dx, y + dy, c));
  return img;
}

// Frame j is frame i moved by (2.3, -1.6) px: j(x) = i(x - t), so the flow i -> j is +t.
TEST(ClassicalFlow, RecoversASubPixelTranslation) {
  const ImageF i = textured(160, 120, 0.0, 0.0);
  const ImageF j = textured(160, 120, -2.3, 1.6);
  const ClassicalFlow f = classical_flow(i, j);
  std::vector<double> err;
  int consistent = 0, interior = 0;
  for (int y = 12; y < 108; ++y)
    for (int x = 12; x < 148; ++x) {
      err.push_back(std::hypot(static_cast<double>(f.forward.u(x, y)) - 2.3, static_cast<double>(f.forward.v(x, y)) + 1.6));
      ++interior;
      consistent += f.consistent[f.forward.index(x, y)];
    }
  std::nth_element(err.begin(), err.begin() + static_cast<std::ptrdiff_t>(err.size() / 2), err.end());
  // 0.05 px: DIS with variational refinement at full resolution on a smooth, noise-free texture.
  EXPECT_LT(err[err.size() / 2], 0.05);
  EXPECT_GT(consistent, interior * 9 / 10);
  EXPECT_THROW(classical_flow(i, textured(80, 60, 0, 0)), InputError);
}

TEST(ClassicalFlow, ForwardBackwardConsistencyOnConstructedFields) {
  bake::FlowField forward(20, 10, true), backward(20, 10, true), wrong(20, 10, true);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) {
      forward.set(x, y, 3.0f, 0.0f);
      backward.set(x, y, -3.0f, 0.0f);
      wrong.set(x, y, -1.0f, 0.0f);
    }
  const auto ok = forward_backward_consistent(forward, backward, 0.01, 0.5);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x)
      // Targets x + 3 beyond the last pixel centre of frame j (x + 3 > 19.5 - 0.5) have no backward flow.
      EXPECT_EQ(ok[forward.index(x, y)], x + 3 <= 19 ? 1 : 0) << x;
  // |3 - 1|^2 = 4 > 0.01 * (9 + 1) + 0.5: inconsistent everywhere.
  for (std::uint8_t v : forward_backward_consistent(forward, wrong, 0.01, 0.5)) EXPECT_EQ(v, 0);
}

}  // namespace
}  // namespace adf::validate
