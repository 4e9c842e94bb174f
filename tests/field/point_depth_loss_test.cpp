#include "adf/field/point_depth_loss.h"

#include <gtest/gtest.h>

#include <vector>

#include "adf/field/volume_render.h"

namespace adf::field {
namespace {

TEST(PointDepthLoss, CostIsRelativeAndBounded) {
  EXPECT_EQ(point_depth_cost(2.0, 2.0), 0.0);
  // Half at the tolerance, on either side, at any distance.
  const double s = kPointDepthTolerance;
  for (const double t_point : {0.1, 2.0, 40.0}) {
    EXPECT_NEAR(point_depth_cost(t_point * (1 + s), t_point), 0.5, 1e-12);  // 1e-12: double rounding
    EXPECT_NEAR(point_depth_cost(t_point * (1 - s), t_point), 0.5, 1e-12);
  }
  // A floater a tenth of the way to the point, or weight far behind it, costs about its mass.
  EXPECT_GT(point_depth_cost(0.2, 2.0), 0.99);
  EXPECT_GT(point_depth_cost(40.0, 2.0), 0.99);
  EXPECT_LT(point_depth_cost(1e6, 2.0), 1.0);
}

// A ray with a floater (density at t in [0.3, 0.5]) in front of the point's surface (t = 2):
// the chain rule through the compositor matches finite differences, and the floater's density
// gradient is positive (thinning it lowers the loss), the surface's in front of the point too.
TEST(PointDepthLoss, ChainRuleToSigmaMatchesFiniteDifferencesAndThinsFloaters) {
  const double t_point = 2.0;
  std::vector<double> t_start, t_end, sigma;
  for (int i = 0; i < 40; ++i) {
    const double t = 0.1 + 0.05 * i;
    t_start.push_back(t);
    t_end.push_back(t + 0.05);
    const bool floater = t >= 0.3 && t < 0.5;
    const bool surface = t >= 1.95;
    sigma.push_back(floater ? 1.5 : surface ? 20.0 : 0.01);
  }
  const int n = static_cast<int>(sigma.size());
  const std::vector<double> rgb(3 * static_cast<size_t>(n), 0.0);
  const auto loss_of_sigma = [&](const std::vector<double>& s) {
    std::vector<double> w(static_cast<size_t>(n));
    composite_ray(n, s.data(), rgb.data(), t_start.data(), t_end.data(), Eigen::Vector3d::Zero(), 0.0, w.data());
    return point_depth_loss(n, w.data(), t_start.data(), t_end.data(), t_point);
  };
  std::vector<double> w(static_cast<size_t>(n)), dl_dw(static_cast<size_t>(n), 0.0), dl_dsigma(static_cast<size_t>(n));
  const auto out =
      composite_ray(n, sigma.data(), rgb.data(), t_start.data(), t_end.data(), Eigen::Vector3d::Zero(), 0.0, w.data());
  point_depth_loss_backward(n, t_start.data(), t_end.data(), t_point, 1.0, dl_dw.data());
  weights_backward_to_sigma(out.n_used, sigma.data(), t_start.data(), t_end.data(), w.data(), dl_dw.data(), 0.0,
                            dl_dsigma.data());
  const double h = 1e-6;
  for (int k = 0; k < n; ++k) {
    std::vector<double> sp = sigma, sm = sigma;
    sp[static_cast<size_t>(k)] += h;
    sm[static_cast<size_t>(k)] -= h;
    const double fd = (loss_of_sigma(sp) - loss_of_sigma(sm)) / (2 * h);
    EXPECT_NEAR(dl_dsigma[static_cast<size_t>(k)], fd, 1e-7) << "sample " << k;  // 1e-7: central FD, h = 1e-6
  }
  for (int k = 4; k < 8; ++k) EXPECT_GT(dl_dsigma[static_cast<size_t>(k)], 0.0) << "floater sample " << k;
}

}  // namespace
}  // namespace adf::field
