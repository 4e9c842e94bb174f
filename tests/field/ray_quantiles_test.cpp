#include "adf/field/ray_quantiles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "adf/field/volume_render.h"

namespace adf::field {
namespace {

// A ray sampled on a uniform lattice of dt over [0, t_max), density at interval midpoints,
// composited in double (as the renderer does with the network's sigma).
struct Sampled {
  std::vector<double> t_start, t_end, sigma, weights;
  RayComposite<double> out;
  int n() const { return static_cast<int>(t_start.size()); }
};

Sampled sample(const std::function<double(double)>& sigma_of_t, double t_max, double dt) {
  Sampled s;
  for (double t = 0.0; t < t_max - 0.5 * dt; t += dt) {
    s.t_start.push_back(t);
    s.t_end.push_back(t + dt);
    s.sigma.push_back(sigma_of_t(t + 0.5 * dt));
  }
  std::vector<double> rgb(3 * s.t_start.size(), 0.5);
  s.weights.resize(s.t_start.size());
  s.out = composite_ray(s.n(), s.sigma.data(), rgb.data(), s.t_start.data(), s.t_end.data(),
                        Eigen::Vector3d::Zero(), 0.0, s.weights.data());
  return s;
}

double quantile(const Sampled& s, double q) {
  return weight_quantile(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data(), q);
}

TEST(RayQuantiles, ExactInsideOneInterval) {
  // One interval of constant density: C(t) = 1 - exp(-sigma (t - t0)) exactly.
  const double sigma = 2.5, t0 = 1.0, t1 = 2.0;
  std::vector<double> rgb(3, 0.0), w(1);
  composite_ray(1, &sigma, rgb.data(), &t0, &t1, Eigen::Vector3d::Zero(), 0.0, w.data());
  for (const double q : {0.05, 0.3, 0.5, 0.9}) {
    const double t = weight_quantile(1, w.data(), &t0, &t1, q);
    EXPECT_NEAR(t, t0 - std::log1p(-q) / sigma, 1e-12);  // 1e-12: double log1p rounding
    EXPECT_NEAR(weight_before(1, w.data(), &t0, &t1, t), q, 1e-12);  // 1e-12: as above
  }
  EXPECT_EQ(weight_quantile(1, w.data(), &t0, &t1, 0.95), kNoSurface<double>);  // w = 0.918
}

TEST(RayQuantiles, OpaqueStepGivesItsDistance) {
  const double dt = 1e-3;
  for (const double t_surface : {0.7, 1.23456, 3.0}) {
    const Sampled s = sample([&](double t) { return t < t_surface ? 0.0 : 1e4; }, 4.0, dt);
    // dt: the lattice resolves the step to one interval.
    EXPECT_NEAR(quantile(s, 0.5), t_surface, dt);
    // In front of the surface nothing occludes, one interval behind it everything does.
    EXPECT_NEAR(weight_before(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data(), t_surface - 0.1), 0.0, 1e-12);  // empty space: exactly 0
    // 1e-8: 3 dt behind the step at least two opaque intervals (a = 10 each) leave e^-20.
    EXPECT_NEAR(weight_before(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data(), t_surface + 3 * dt), 1.0, 1e-8);
  }
}

TEST(RayQuantiles, SmoothSurfaceMatchesTheGaussianCdf) {
  // Cumulative weight C(t) = Phi((t - mu) / s): density = hazard phi / (1 - Phi) / s.
  const double mu = 1.5, s = 0.05;
  const auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); };
  const auto tail = [](double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); };
  const Sampled ray = sample([&](double t) { const double z = (t - mu) / s; return phi(z) / tail(z) / s; },
                             3.0, 1e-3);
  // 1e-4: midpoint-density quadrature error O(dt^2 sigma'') with dt = 1e-3, s = 0.05.
  EXPECT_NEAR(quantile(ray, 0.5), mu, 1e-4);
  const double z90 = 1.2815515655446004;  // Phi^{-1}(0.9)
  EXPECT_NEAR(quantile(ray, 0.1), mu - z90 * s, 1e-4);  // 1e-4: as above
  EXPECT_NEAR(quantile(ray, 0.9), mu + z90 * s, 1e-4);  // 1e-4: as above
  const double conf = field_confidence(ray.n(), ray.weights.data(), ray.t_start.data(), ray.t_end.data());
  EXPECT_NEAR(conf, z90 * s / mu, 1e-4);  // 1e-4: from the two quantiles' tolerance / (2 mu)
  // AO and quantile invert each other to rounding.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uq(0.01, 0.99);
  for (int i = 0; i < 100; ++i) {
    const double q = uq(rng);
    const double t = quantile(ray, q);
    EXPECT_NEAR(weight_before(ray.n(), ray.weights.data(), ray.t_start.data(), ray.t_end.data(), t), q, 1e-9);  // 1e-9: rounding of C over 3000 terms
  }
}

TEST(RayQuantiles, TwoSurfacesMidpointInsideTheFirst) {
  // First surface: slab [1, 1.05] with opacity 0.6; second: an opaque wall at 2.
  const double sigma1 = -std::log(0.4) / 0.05;
  const Sampled s = sample([&](double t) { return (t >= 1.0 && t < 1.05) ? sigma1 : (t >= 2.0 ? 1e4 : 0.0); },
                           3.0, 1e-3);
  const double mid = quantile(s, 0.5);
  EXPECT_GT(mid, 1.0);
  EXPECT_LT(mid, 1.05);
  // 1e-9: the slab boundaries lie on the lattice, so the exact inversion is exact.
  EXPECT_NEAR(mid, 1.0 + std::log(2.0) / sigma1, 1e-9);
}

TEST(RayQuantiles, FaintFloaterPullsTheExpectedDepthButNotTheMidpoint) {
  // 20% opaque floater at [0.5, 0.52], opaque wall at 2.
  const double sigma_f = -std::log(0.8) / 0.02;
  const Sampled s = sample([&](double t) { return (t >= 0.5 && t < 0.52) ? sigma_f : (t >= 2.0 ? 1e4 : 0.0); },
                           3.0, 1e-3);
  EXPECT_NEAR(quantile(s, 0.5), 2.0, 1e-3);  // 1e-3: one interval, the wall's resolution
  const double expected = s.out.depth_expected / s.out.opacity;
  EXPECT_NEAR(expected, 0.2 * 0.51 + 0.8 * 2.0, 2e-3);  // 2e-3: interval midpoints vs exact means
  EXPECT_LT(expected, 2.0 - 0.25);
  // M_conf is wide (t_l on the floater, t_h on the wall).
  const double conf = field_confidence(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data());
  EXPECT_GT(conf, 0.5);
}

// Closed forms below: every density is piecewise constant with its pieces starting and ending on
// the sample lattice, so the compositor's constant-density intervals are the exact model and the
// quantiles invert the exact cumulative weight; the tolerances are rounding of the lattice
// (t accumulated by repeated addition of dt) and of the log1p inversion.

TEST(RayQuantiles, OneExponentialSurfaceMatchesItsClosedForm) {
  // Constant density sigma from t0 on: C(t) = 1 - exp(-sigma (t - t0)), quantile t0 - ln(1 - q) / sigma.
  const double t0 = 1.2, sigma = 40.0;
  const Sampled s = sample([&](double t) { return t >= t0 ? sigma : 0.0; }, 3.0, 1e-3);
  for (const double q : {0.1, 0.5, 0.9}) {
    const double exact = t0 - std::log1p(-q) / sigma;
    EXPECT_NEAR(quantile(s, q), exact, 1e-9) << "q " << q;  // 1e-9: lattice rounding (see above)
    EXPECT_NEAR(weight_before(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data(), exact), q, 1e-9)
        << "q " << q;  // 1e-9: as above
  }
  const double conf = field_confidence(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data());
  const double t_low = t0 - std::log1p(-0.1) / sigma, t_high = t0 - std::log1p(-0.9) / sigma;
  EXPECT_NEAR(conf, (t_high - t_low) / (t_high + t_low), 1e-9);  // 1e-9: as above
}

TEST(RayQuantiles, TwoSurfacesQuantilesMatchTheirClosedForms) {
  // A slab [1, 1.05] of opacity a = 0.3, then a medium of density sigma2 from 2 on:
  //   C(t) = 1 - exp(-sigma1 (t - 1))               on [1, 1.05]
  //   C(t) = a + (1 - a) (1 - exp(-sigma2 (t - 2)))  from 2.
  const double a = 0.3, sigma1 = -std::log1p(-a) / 0.05, sigma2 = 25.0;
  const Sampled s = sample([&](double t) { return (t >= 1.0 && t < 1.05) ? sigma1 : (t >= 2.0 ? sigma2 : 0.0); },
                           3.0, 1e-3);
  const auto second = [&](double q) { return 2.0 - std::log1p(-(q - a) / (1.0 - a)) / sigma2; };
  EXPECT_NEAR(quantile(s, 0.1), 1.0 - std::log1p(-0.1) / sigma1, 1e-9);  // 1e-9: lattice rounding
  EXPECT_NEAR(quantile(s, 0.5), second(0.5), 1e-9);                       // 1e-9: as above
  EXPECT_NEAR(quantile(s, 0.9), second(0.9), 1e-9);                       // 1e-9: as above
  // Between the surfaces the cumulative weight rests at a: any q <= a lands in the slab.
  EXPECT_LE(quantile(s, a - 1e-6), 1.05 + 1e-9);  // 1e-9: as above
  EXPECT_NEAR(weight_before(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data(), 1.5), a, 1e-12);  // rounding
}

TEST(RayQuantiles, FloaterInFrontQuantilesMatchTheirClosedForms) {
  // A 20% floater on [0.5, 0.52] in front of a surface of density sigma from 2 on: t_low lies
  // on the floater (0.1 < 0.2), the midpoint and t_high on the surface.
  const double f = 0.2, sigma_f = -std::log1p(-f) / 0.02, sigma = 60.0;
  const Sampled s = sample([&](double t) { return (t >= 0.5 && t < 0.52) ? sigma_f : (t >= 2.0 ? sigma : 0.0); },
                           3.0, 1e-3);
  const auto surface = [&](double q) { return 2.0 - std::log1p(-(q - f) / (1.0 - f)) / sigma; };
  const double t_low = 0.5 - std::log1p(-0.1) / sigma_f, t_mid = surface(0.5), t_high = surface(0.9);
  EXPECT_NEAR(quantile(s, 0.1), t_low, 1e-9);   // 1e-9: lattice rounding
  EXPECT_NEAR(midpoint_depth(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data()), t_mid, 1e-9);  // as above
  EXPECT_NEAR(quantile(s, 0.9), t_high, 1e-9);  // 1e-9: as above
  const double conf = field_confidence(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data());
  EXPECT_NEAR(conf, (t_high - t_low) / (t_high + t_low), 1e-9);  // 1e-9: as above
  // The float flavour the renderers use: 2e-5 ~ float32 rounding of t ~ 2 accumulated over the
  // cumulative sum of ~1000 weights.
  std::vector<float> w(s.weights.begin(), s.weights.end()), t0(s.t_start.begin(), s.t_start.end()),
      t1(s.t_end.begin(), s.t_end.end());
  EXPECT_NEAR(static_cast<double>(midpoint_depth(s.n(), w.data(), t0.data(), t1.data())), t_mid, 2e-5);
  EXPECT_NEAR(static_cast<double>(weight_quantile(s.n(), w.data(), t0.data(), t1.data(), 0.1f)), t_low, 2e-5);
}

TEST(RayQuantiles, NotEnoughWeightIsNone) {
  const double sigma_f = -std::log(0.7) / 0.02;  // a single 30% floater
  const Sampled s = sample([&](double t) { return (t >= 0.5 && t < 0.52) ? sigma_f : 0.0; }, 3.0, 1e-3);
  EXPECT_EQ(quantile(s, 0.5), kNoSurface<double>);
  EXPECT_EQ(field_confidence(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data()), kNoSurface<double>);
  EXPECT_TRUE(std::isfinite(quantile(s, 0.1)));
  EXPECT_NEAR(weight_before(s.n(), s.weights.data(), s.t_start.data(), s.t_end.data(), 2.5), 0.3, 1e-12);  // rounding
  // Float flavour agrees.
  std::vector<float> w(s.weights.begin(), s.weights.end()), t0(s.t_start.begin(), s.t_start.end()),
      t1(s.t_end.begin(), s.t_end.end());
  EXPECT_EQ(midpoint_depth(s.n(), w.data(), t0.data(), t1.data()), kNoSurface<float>);
}

}  // namespace
}  // namespace adf::field
