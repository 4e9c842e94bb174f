// The training pass (private to the trainer: src/field/training_pass.h) against a plain
// reference: whole rays marched at once, every sample through one forward, composited up to the
// cut-off and run backward. The pass marches each ray lazily in rounds sized by its optical
// depth, evaluates them wavefront style and lays them out by ray afterwards; none of that may
// change a ray's samples, its cut-off, its loss or a gradient.
#include "training_pass.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "adf/field/ray_marcher.h"
#include "adf/field/trainer.h"
#include "adf/field/volume_render.h"
#include "analytic_scene.h"
#include "test_fields.h"

namespace adf::field {
namespace {

struct ReferencePass {
  double loss_sum = 0.0;
  std::int64_t used = 0;
};

// What TrainingPass::run computes, the straightforward way (one pass holds all rays).
ReferencePass reference_pass(const Model& model, const TrainingPixels& pixels, Pcg32& rng, int n_rays,
                             const TrainingPassSettings& settings, GradientBuffer& grads) {
  const RayMarchOptions& march = model.march;
  const auto cap = static_cast<size_t>(march.max_samples_per_ray);
  std::vector<Eigen::Vector3f> targets(static_cast<size_t>(n_rays));
  std::vector<std::int64_t> begin(static_cast<size_t>(n_rays) + 1, 0);
  std::vector<float> t_start, t_end, pos_work(3 * cap);
  std::vector<Eigen::Vector3f> pos, dirs;
  for (size_t r = 0; r < targets.size(); ++r) {
    Ray ray;
    float alpha = 1.0f;
    pixels.sample(rng, ray, targets[r], alpha);
    const float jitter = rng.next_float();
    const size_t b = t_start.size();
    t_start.resize(b + cap), t_end.resize(b + cap);
    const int k = march_ray(ray.origin, ray.dir, march.t_near, march.t_far, jitter, &model.occupancy, march,
                            SampleSpan{t_start.data() + b, t_end.data() + b, pos_work.data(), static_cast<std::int64_t>(cap)});
    t_start.resize(b + static_cast<size_t>(k)), t_end.resize(b + static_cast<size_t>(k));
    for (int i = 0; i < k; ++i) {
      const float* p = pos_work.data() + 3 * i;
      pos.push_back(grid_coord_from_work(Eigen::Vector3f(p[0], p[1], p[2])));
      dirs.push_back(ray.dir);
    }
    begin[r + 1] = static_cast<std::int64_t>(t_start.size());
  }
  const size_t n = pos.size();
  std::vector<float> sigma(n), weights(n), dl_dsigma(n, 0.0f);
  std::vector<Eigen::Vector3f> rgb(n), dl_drgb(n, Eigen::Vector3f::Zero());
  Workspace ws;
  model.field.forward(pos, dirs, sigma, rgb, ws);
  ReferencePass out;
  const float od_max = -std::log(settings.transmittance_min);
  for (size_t r = 0; r < targets.size(); ++r) {
    const std::int64_t b = begin[r];
    const int k_all = static_cast<int>(begin[r + 1] - b);
    int used = 0;  // sample i is used when the optical depth in front of it is within the cut-off
    for (float od = 0.0f; used < k_all && od <= od_max; ++used) {
      const auto i = static_cast<size_t>(b + used);
      od += sigma[i] * (t_end[i] - t_start[i]);
    }
    const auto i0 = static_cast<size_t>(b);
    const RayComposite<float> c = composite_ray<float>(used, sigma.data() + i0, rgb[i0].data(), t_start.data() + i0,
                                                       t_end.data() + i0, settings.background,
                                                       settings.transmittance_min, weights.data() + i0);
    const Eigen::Vector3f err = c.rgb - targets[r];
    out.loss_sum += static_cast<double>(err.squaredNorm()) / 3.0;
    RayCompositeGrad<float> g;
    g.rgb = err * (2.0f / 3.0f * settings.inv_rays);
    composite_ray_backward<float>(used, sigma.data() + i0, rgb[i0].data(), t_start.data() + i0, t_end.data() + i0,
                                  settings.background, weights.data() + i0, c, g, nullptr, dl_dsigma.data() + i0,
                                  dl_drgb[i0].data());
    out.used += used;
  }
  model.field.backward(ws, dl_dsigma, dl_drgb, grads);
  return out;
}

std::vector<float> summed(GradientBuffer& buffer, const ParamLayout& layout) {
  Gradients g;
  g.allocate(layout);
  reduce_gradients(std::span<GradientBuffer>(&buffer, 1), g);
  return {g.values.begin(), g.values.end()};
}

TEST(TrainingPass, LazyRoundsGiveTheGradientsOfWholeRayMarching) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
  // A briefly trained sphere with an updated occupancy grid: rays skip empty cells, some reach
  // the cut-off on the sphere within a few rounds, others pass it and run to t_far.
  const test::AnalyticScene a = test::make_analytic_scene(8, 32, 24);
  TrainOptions options;
  options.steps = 60;
  options.target_samples_per_step = 1 << 14;
  options.threads = 1;
  options.seed = 3;
  options.occupancy_warmup_steps = 16;
  options.occupancy_interval = 8;
  options.distortion_weight = 0.0f;
  Trainer trainer(a.scene, adf::test::trainable_test_config(), options);
  trainer.train();
  const Model& model = trainer.model();
  ASSERT_LT(model.occupancy.occupied_count(), model.occupancy.n_cells() * 9 / 10);  // the grid skips space

  const TrainingPixels pixels(a.scene, [&] {
    std::vector<int> v(a.scene.views.size());
    std::iota(v.begin(), v.end(), 0);
    return v;
  }());
  constexpr int kRays = 400;
  TrainingPassSettings settings;
  settings.first_segment = 16, settings.max_segment = 8, settings.min_segment = 4;
  settings.expected_samples_per_ray = 20.0f;  // all 400 rays in one pass
  settings.inv_rays = 1.0f / kRays;

  GradientBuffer pass_grads(model.field.layout()), ref_grads(model.field.layout());
  Pcg32 rng_pass(11, 2), rng_ref(11, 2);
  TrainingPass pass;
  pass.run(model, pixels, rng_pass, kRays, settings, pass_grads);
  const ReferencePass ref = reference_pass(model, pixels, rng_ref, kRays, settings, ref_grads);

  EXPECT_EQ(pass.used_samples(), ref.used);
  EXPECT_GT(pass.evaluated_samples(), pass.used_samples());  // some rays stop inside a round
  // The per-sample network values are bit-identical (same inputs, per-sample kernels); losses and
  // gradients are sums over the same terms in another order: float round-off only.
  EXPECT_NEAR(pass.loss_sum(), ref.loss_sum, 1e-5 * ref.loss_sum);
  const std::vector<float> gp = summed(pass_grads, model.field.layout());
  const std::vector<float> gr = summed(ref_grads, model.field.layout());
  ASSERT_EQ(gp.size(), gr.size());
  float scale = 0.0f;
  for (const float v : gr) scale = std::max(scale, std::abs(v));
  ASSERT_GT(scale, 0.0f);
  size_t worst = 0;
  for (size_t i = 0; i < gp.size(); ++i)
    if (std::abs(gp[i] - gr[i]) > std::abs(gp[worst] - gr[worst])) worst = i;
  // 1e-4 of the largest gradient: a block of 128 samples sums ~1e2 terms per weight in float.
  EXPECT_LE(std::abs(gp[worst] - gr[worst]), 1e-4f * scale) << "parameter " << worst;
}

}  // namespace
}  // namespace adf::field
