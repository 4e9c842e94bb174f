#include "adf/field/field_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>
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
  render_rays(model, rays, out, options);
  return out;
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
