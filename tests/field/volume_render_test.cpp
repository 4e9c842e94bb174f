#include "adf/field/volume_render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace adf::field {
namespace {

using Vec3d = Eigen::Vector3d;

struct Ray {
  std::vector<double> sigma, rgb, t_start, t_end;
  int n() const { return static_cast<int>(sigma.size()); }
};

// Sorted random intervals with random gaps.
Ray random_ray(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> len(0.01, 0.2), gap(0.0, 0.1), sig(0.0, 8.0), col(0.0, 1.0);
  Ray ray;
  double t = 0.3;
  for (int i = 0; i < n; ++i) {
    t += (i % 3 == 0) ? gap(rng) : 0.0;
    ray.t_start.push_back(t);
    t += len(rng);
    ray.t_end.push_back(t);
    ray.sigma.push_back(sig(rng));
    for (int k = 0; k < 3; ++k) ray.rgb.push_back(col(rng));
  }
  return ray;
}

TEST(VolumeRender, ConstantSlabMatchesClosedForm) {
  const double sigma = 3.0, a = 0.5, b = 1.7;
  const int n = 64;
  const double dt = (b - a) / n;
  Ray ray;
  for (int i = 0; i < n; ++i) {
    ray.t_start.push_back(a + i * dt);
    ray.t_end.push_back(a + (i + 1) * dt);
    ray.sigma.push_back(sigma);
    ray.rgb.insert(ray.rgb.end(), {0.2, 0.5, 0.9});
  }
  const Vec3d background(1.0, 0.0, 0.25);
  std::vector<double> w(n);
  const auto out = composite_ray(n, ray.sigma.data(), ray.rgb.data(), ray.t_start.data(),
                                 ray.t_end.data(), background, 0.0, w.data());
  const double transmittance = std::exp(-sigma * (b - a));
  EXPECT_NEAR(out.transmittance, transmittance, 1e-14);  // 1e-14: double rounding over 64 terms
  EXPECT_NEAR(out.opacity, 1.0 - transmittance, 1e-14);
  double depth = 0.0;
  for (int i = 0; i < n; ++i) {
    const double closed = std::exp(-sigma * (ray.t_start[i] - a)) * (1.0 - std::exp(-sigma * dt));
    EXPECT_NEAR(w[i], closed, 1e-14);  // 1e-14: as above
    depth += closed * 0.5 * (ray.t_start[i] + ray.t_end[i]);
  }
  EXPECT_NEAR(out.depth_expected, depth, 1e-13);  // 1e-13: sum of 64 products ~1
  const Vec3d rgb = (1.0 - transmittance) * Vec3d(0.2, 0.5, 0.9) + transmittance * background;
  EXPECT_LT((out.rgb - rgb).norm(), 1e-13);  // 1e-13: as above
  // The continuous limit of the depth: the mean of an exponential truncated to [a, b].
  const double continuous =
      a + 1.0 / sigma - (b - a) * transmittance / (1.0 - transmittance);
  // 1e-3: midpoint quadrature with dt = 0.019 has error O(sigma dt^2).
  EXPECT_NEAR(out.depth_expected / out.opacity, continuous, 1e-3);
}

TEST(VolumeRender, EarlyTerminationDropsHiddenSamples) {
  std::vector<double> sigma{0.0, 1e3, 5.0, 5.0}, t0{0.0, 1.0, 2.0, 3.0}, t1{1.0, 2.0, 3.0, 4.0};
  std::vector<double> rgb(12, 0.5), w(4), dsigma(4), drgb(12);
  const auto out = composite_ray(4, sigma.data(), rgb.data(), t0.data(), t1.data(), Vec3d::Zero(),
                                 1e-4, w.data());
  EXPECT_EQ(out.n_used, 2);
  EXPECT_EQ(w[2], 0.0);
  EXPECT_EQ(w[3], 0.0);
  RayCompositeGrad<double> grad;
  grad.rgb = Vec3d(1, 1, 1);
  composite_ray_backward(4, sigma.data(), rgb.data(), t0.data(), t1.data(), Vec3d::Zero(), w.data(),
                         out, grad, static_cast<const double*>(nullptr), dsigma.data(), drgb.data());
  EXPECT_EQ(dsigma[2], 0.0);
  EXPECT_EQ(drgb[9], 0.0);
}

double loss_of(const Ray& ray, const Vec3d& background, const RayCompositeGrad<double>& g,
               const std::vector<double>& extra) {
  std::vector<double> w(static_cast<std::size_t>(ray.n()));
  const auto out = composite_ray(ray.n(), ray.sigma.data(), ray.rgb.data(), ray.t_start.data(),
                                 ray.t_end.data(), background, 0.0, w.data());
  double l = g.rgb.dot(out.rgb) + g.opacity * out.opacity + g.depth_expected * out.depth_expected;
  for (int i = 0; i < ray.n(); ++i) l += extra[static_cast<std::size_t>(i)] * w[static_cast<std::size_t>(i)];
  return l;
}

TEST(VolumeRender, BackwardMatchesFiniteDifferences) {
  std::mt19937 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Ray ray = random_ray(rng, 1 + trial * 3);
    const int n = ray.n();
    const Vec3d background(normal(rng), normal(rng), normal(rng));
    RayCompositeGrad<double> g;
    g.rgb = Vec3d(normal(rng), normal(rng), normal(rng));
    g.opacity = normal(rng);
    g.depth_expected = normal(rng);
    std::vector<double> extra(static_cast<std::size_t>(n));
    for (double& e : extra) e = normal(rng);

    std::vector<double> w(static_cast<std::size_t>(n)), dsigma(static_cast<std::size_t>(n)),
        drgb(static_cast<std::size_t>(3 * n));
    const auto out = composite_ray(n, ray.sigma.data(), ray.rgb.data(), ray.t_start.data(),
                                   ray.t_end.data(), background, 0.0, w.data());
    composite_ray_backward(n, ray.sigma.data(), ray.rgb.data(), ray.t_start.data(), ray.t_end.data(),
                           background, w.data(), out, g, extra.data(), dsigma.data(), drgb.data());
    const double h = 1e-6;
    for (int i = 0; i < n; ++i) {
      Ray plus = ray, minus = ray;
      plus.sigma[static_cast<std::size_t>(i)] += h;
      minus.sigma[static_cast<std::size_t>(i)] -= h;
      const double fd = (loss_of(plus, background, g, extra) - loss_of(minus, background, g, extra)) / (2 * h);
      // 1e-7: central differences in double, h = 1e-6, loss curvature O(1).
      EXPECT_NEAR(dsigma[static_cast<std::size_t>(i)], fd, 1e-7) << "trial " << trial << " i " << i;
      for (int k = 0; k < 3; ++k) {
        Ray cp = ray, cm = ray;
        cp.rgb[static_cast<std::size_t>(3 * i + k)] += h;
        cm.rgb[static_cast<std::size_t>(3 * i + k)] -= h;
        const double fdc = (loss_of(cp, background, g, extra) - loss_of(cm, background, g, extra)) / (2 * h);
        EXPECT_NEAR(drgb[static_cast<std::size_t>(3 * i + k)], fdc, 1e-7);  // 1e-7: as above
      }
    }
  }
}

TEST(VolumeRender, FloatAgreesWithDouble) {
  std::mt19937 rng(5);
  const Ray ray = random_ray(rng, 200);
  const int n = ray.n();
  std::vector<float> sigma(ray.sigma.begin(), ray.sigma.end()), rgb(ray.rgb.begin(), ray.rgb.end()),
      t0(ray.t_start.begin(), ray.t_start.end()), t1(ray.t_end.begin(), ray.t_end.end());
  std::vector<float> wf(static_cast<std::size_t>(n));
  std::vector<double> wd(static_cast<std::size_t>(n));
  const auto of = composite_ray(n, sigma.data(), rgb.data(), t0.data(), t1.data(),
                                Eigen::Vector3f(0.1f, 0.2f, 0.3f), 0.0f, wf.data());
  const auto od = composite_ray(n, ray.sigma.data(), ray.rgb.data(), ray.t_start.data(), ray.t_end.data(),
                                Vec3d(0.1, 0.2, 0.3), 0.0, wd.data());
  // 1e-5: float inputs rounded to 6e-8 relative, 200 samples, outputs ~1.
  EXPECT_NEAR(static_cast<double>(of.opacity), od.opacity, 1e-5);
  EXPECT_LT((of.rgb.cast<double>() - od.rgb).norm(), 1e-5);
}

}  // namespace
}  // namespace adf::field
