#include "adf/field/distortion_loss.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "adf/field/volume_render.h"

namespace adf::field {
namespace {

struct Intervals {
  std::vector<double> t_start, t_end, s_start, s_end, sigma;
};

Intervals random_intervals(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> len(0.005, 0.3), gap(0.0, 0.4), sig(0.0, 5.0);
  Intervals iv;
  double t = 0.05;
  for (int i = 0; i < n; ++i) {
    if (i % 4 == 0) t += gap(rng);
    iv.t_start.push_back(t);
    t *= 1.0 + len(rng);  // spans the unit region and the background
    t += 0.01;
    iv.t_end.push_back(t);
    iv.sigma.push_back(sig(rng));
  }
  iv.s_start.resize(static_cast<std::size_t>(n));
  iv.s_end.resize(static_cast<std::size_t>(n));
  normalize_intervals(n, iv.t_start.data(), iv.t_end.data(), iv.s_start.data(), iv.s_end.data());
  return iv;
}

TEST(DistortionLoss, NormalizedDistanceIsContinuousAndBounded) {
  EXPECT_DOUBLE_EQ(normalized_ray_distance(1.0), 0.5);
  // 1e-9: the two branches meet with slope 1/2 at t = 1.
  EXPECT_NEAR(normalized_ray_distance(1.0 + 1e-9), 0.5 + 0.5e-9, 1e-15);
  EXPECT_LT(normalized_ray_distance(1e6), 1.0);
  EXPECT_LT(normalized_ray_distance(10.0), normalized_ray_distance(11.0));
}

TEST(DistortionLoss, MatchesBruteForceDoubleSum) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uw(0.0, 0.1);
  for (int n : {1, 2, 5, 40, 200}) {
    const Intervals iv = random_intervals(rng, n);
    std::vector<double> w(static_cast<std::size_t>(n));
    for (double& x : w) x = uw(rng);
    const double fast = distortion_loss(n, w.data(), iv.s_start.data(), iv.s_end.data());
    const double brute = distortion_loss_reference(n, w.data(), iv.s_start.data(), iv.s_end.data());
    EXPECT_NEAR(fast, brute, 1e-12 * std::max(1.0, brute));  // 1e-12: double sums of n^2 terms
  }
}

TEST(DistortionLoss, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uw(0.0, 0.1);
  const int n = 30;
  const Intervals iv = random_intervals(rng, n);
  std::vector<double> w(n);
  for (double& x : w) x = uw(rng);
  std::vector<double> grad(n, 0.0);
  distortion_loss_backward(n, w.data(), iv.s_start.data(), iv.s_end.data(), 1.0, grad.data());
  const double h = 1e-6;
  for (int k = 0; k < n; ++k) {
    std::vector<double> wp = w, wm = w;
    wp[static_cast<std::size_t>(k)] += h;
    wm[static_cast<std::size_t>(k)] -= h;
    const double fd = (distortion_loss(n, wp.data(), iv.s_start.data(), iv.s_end.data()) -
                       distortion_loss(n, wm.data(), iv.s_start.data(), iv.s_end.data())) / (2 * h);
    EXPECT_NEAR(grad[static_cast<std::size_t>(k)], fd, 1e-8);  // 1e-8: quadratic loss, central FD exact up to rounding
  }
}

TEST(DistortionLoss, ChainRuleToSigmaMatchesFiniteDifferences) {
  std::mt19937 rng(13);
  const int n = 25;
  const Intervals iv = random_intervals(rng, n);
  const std::vector<double> rgb(3 * n, 0.0);
  const auto loss_of_sigma = [&](const std::vector<double>& sigma) {
    std::vector<double> w(n);
    composite_ray(n, sigma.data(), rgb.data(), iv.t_start.data(), iv.t_end.data(),
                  Eigen::Vector3d::Zero(), 0.0, w.data());
    return distortion_loss(n, w.data(), iv.s_start.data(), iv.s_end.data());
  };
  std::vector<double> w(n), dl_dw(n, 0.0), dl_dsigma(n);
  const auto out = composite_ray(n, iv.sigma.data(), rgb.data(), iv.t_start.data(), iv.t_end.data(),
                                 Eigen::Vector3d::Zero(), 0.0, w.data());
  distortion_loss_backward(n, w.data(), iv.s_start.data(), iv.s_end.data(), 1.0, dl_dw.data());
  weights_backward_to_sigma(out.n_used, iv.sigma.data(), iv.t_start.data(), iv.t_end.data(), w.data(),
                            dl_dw.data(), 0.0, dl_dsigma.data());
  const double h = 1e-6;
  for (int k = 0; k < n; ++k) {
    std::vector<double> sp = iv.sigma, sm = iv.sigma;
    sp[static_cast<std::size_t>(k)] += h;
    sm[static_cast<std::size_t>(k)] -= h;
    const double fd = (loss_of_sigma(sp) - loss_of_sigma(sm)) / (2 * h);
    EXPECT_NEAR(dl_dsigma[static_cast<std::size_t>(k)], fd, 1e-8);  // 1e-8: central FD in double, h = 1e-6
  }
}

}  // namespace
}  // namespace adf::field
