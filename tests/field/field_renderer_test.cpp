#include "adf/field/field_renderer.h"
#include "adf/field/wavefront.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>
#include "adf/field/ray_quantiles.h"
#include "adf/field/volume_render.h"
#include "test_fields.h"

namespace adf::field {
namespace {

// An untrained small field with grid values of order one: a haze whose weights spread over
// hundreds of samples per ray, so deferred colour has many small weights to leave black.
Model haze_model() {
  Model model(adf::test::kernel_test_config(11));
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (float& v : model.field.grid_params()) v = u(rng);
  return model;
}

std::vector<Ray> rays_into_the_box(int n) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-0.6f, 0.6f);
  std::vector<Ray> rays;
  for (int i = 0; i < n; ++i) {
    Ray r;
    r.origin = Eigen::Vector3f(0.0f, 0.0f, -2.5f);
    r.dir = (Eigen::Vector3f(u(rng), u(rng), 0.0f) - r.origin).normalized();
    rays.push_back(r);
  }
  return rays;
}

// Renders with the given colour budget; everything else at the defaults.
std::vector<RenderedRay> render(const Model& model, const std::vector<Ray>& rays, float budget) {
  FieldRenderOptions options;
  options.color_weight_budget = budget;
  std::vector<RenderedRay> out;
  render_rays(RenderModel::borrow(model), rays, out, options);
  return out;
}

// finish_ray composites with fast_exp.h's opacities and T_{i+1} = T_i - w_i; composite_ray in
// double (what training's float one approximates) is the truth it must stay within rounding of.
TEST(FieldRenderer, FinishRayMatchesTheDoubleCompositeToFloatRounding) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> len(0.002, 0.05), sig(0.0, 60.0), col(0.0, 1.0), coin(0.0, 1.0);
  const Eigen::Vector3f background(0.3f, 0.6f, 0.1f);
  double max_weight = 0.0, max_rgb = 0.0, max_depth = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 96);
    std::vector<float> sigma(n), rgb(3 * n), t0(n), t1(n), weights(n);
    std::vector<double> sd(n), rd(3 * n), t0d(n), t1d(n), wd(n);
    double t = 1.0;
    for (int i = 0; i < n; ++i) {
      t0[i] = static_cast<float>(t);
      t += len(rng);
      t1[i] = static_cast<float>(t);
      sigma[i] = coin(rng) < 0.3 ? 0.0f : static_cast<float>(sig(rng) * coin(rng) * coin(rng));  // empty, haze, walls
      for (int c = 0; c < 3; ++c) rgb[3 * i + c] = static_cast<float>(col(rng));
      sd[i] = sigma[i], t0d[i] = t0[i], t1d[i] = t1[i];
      for (int c = 0; c < 3; ++c) rd[3 * i + c] = rgb[3 * i + c];
    }
    const float t_min = 1e-3f;
    const RenderedRay r = finish_ray(n, sigma.data(), rgb.data(), t0.data(), t1.data(), background, t_min, weights.data());
    const RayComposite<double> ref = composite_ray<double>(n, sd.data(), rd.data(), t0d.data(), t1d.data(),
                                                           background.cast<double>(), t_min, wd.data());
    // The two may stop one sample apart where the transmittance lands within rounding of t_min;
    // that sample's weight is below t_min, so compare the sums with that slack.
    const double slack = double{t_min};
    for (int i = 0; i < n; ++i)
      max_weight = std::max(max_weight, std::abs(double{weights[i]} - wd[i]) - (wd[i] < slack ? slack : 0.0));
    for (int c = 0; c < 3; ++c) max_rgb = std::max(max_rgb, std::abs(double{r.rgb[c]} - ref.rgb[c]));
    EXPECT_NEAR(r.opacity, ref.opacity, 2 * t_min) << trial;
    if (ref.opacity > 0.6) {
      const double t_mid = weight_quantile<double>(n, wd.data(), t0d.data(), t1d.data(), 0.5);
      max_depth = std::max(max_depth, std::abs(double{r.t_mid} - t_mid) / t_mid);
    }
  }
  // Float rounding: ~1e-7 relative per step over <= 96 samples (measured: 6e-8 weights, 3e-7 rgb,
  // 6e-8 t_mid), plus the t_min slack where the two stop one sample apart.
  EXPECT_LE(max_weight, 1e-6);
  EXPECT_LE(max_rgb, 2e-3 + 1e-5);  // + a possible last sample (weight < t_min) of colour <= 1
  EXPECT_LE(max_depth, 1e-6);
  std::printf("max |weight - double| %.3g, |rgb - double| %.3g, t_mid relative %.3g\n", max_weight, max_rgb, max_depth);
}

TEST(FieldRenderer, DeferredColourStaysWithinItsBudgetAndLeavesDepthAlone) {
  const Model model = haze_model();
  const std::vector<Ray> rays = rays_into_the_box(300);
  const std::vector<RenderedRay> exact = render(model, rays, 0.0f);
  int changed = 0;
  for (const float budget : {1e-3f, 0.05f}) {
    SCOPED_TRACE(budget);
    const std::vector<RenderedRay> deferred = render(model, rays, budget);
    for (size_t i = 0; i < rays.size(); ++i) {
      // Weights, hence depth, opacity and quantiles, never depend on colour: bit-identical.
      EXPECT_EQ(deferred[i].opacity, exact[i].opacity);
      EXPECT_EQ(deferred[i].t_mid, exact[i].t_mid);
      EXPECT_EQ(deferred[i].t_low, exact[i].t_low);
      EXPECT_EQ(deferred[i].t_high, exact[i].t_high);
      EXPECT_EQ(deferred[i].n_samples, exact[i].n_samples);
      // Black samples of total weight <= budget, colours in [0, 1]: each channel moves by at
      // most the budget (plus 1e-5 for float summation of a few hundred terms).
      const float diff = (deferred[i].rgb - exact[i].rgb).cwiseAbs().maxCoeff();
      EXPECT_LE(diff, budget + 1e-5f) << "ray " << i;
      if (budget > 0.01f && diff > 1e-4f) ++changed;
    }
  }
  // The large budget must actually skip colour (else this test would pass for any renderer).
  EXPECT_GT(changed, 30);
}

}  // namespace
}  // namespace adf::field
