#include "adf/field/trainer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <functional>
#include <nlohmann/json.hpp>

#include "adf/core/error.h"
#include "adf/field/checkpoint_file.h"
#include "adf/field/field_renderer.h"
#include "adf/field/model.h"
#include "analytic_scene.h"
#include "support/test_support.h"
#include "test_fields.h"

namespace adf::field {
namespace {


TrainOptions small_options(std::int64_t steps) {
  TrainOptions o;
  o.steps = steps;
  o.target_samples_per_step = 1 << 14;
  o.threads = 2;
  o.seed = 7;
  return o;
}

double mean_psnr(const Model& trained, const Scene& scene) {
  const RenderModel model = RenderModel::borrow(trained);
  double sum = 0.0;
  for (size_t v = 0; v < scene.views.size(); ++v) {
    const RenderedView r = render_view(model, scene.camera_of(static_cast<int>(v)), scene.views[v].cam_from_world);
    sum += psnr(r.rgb, scene.images[v]);
  }
  return sum / static_cast<double>(scene.views.size());
}

TEST(Trainer, TinySceneReachesPsnrWithinStepBudget) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const test::AnalyticScene a = test::make_analytic_scene(12, 48, 36);
  TrainOptions options = small_options(250);
  options.target_samples_per_step = 1 << 16;  // early steps march ~700 samples a ray
  Trainer trainer(a.scene, adf::test::trainable_test_config(), options);
  const TrainResult result = trainer.train();
  EXPECT_EQ(result.steps, 250);
  // 24 dB: a textured sphere on a smooth environment; a field that learnt nothing scores ~12 dB
  // (the mean colour).
  EXPECT_GT(mean_psnr(trainer.model(), a.scene), 24.0);
}

TEST(Trainer, RandomBackgroundLearnsTransparency) {
  // RGBA views of the sphere alone (no environment), composited over white at load. Trained over
  // a random colour per ray, the field must leave the background empty: rendered over black it
  // matches the truth composited over black. Re-compositing the target wrongly (or not at all)
  // makes the targets of transparent pixels disagree with the random background, and the field
  // then explains them with density.
  const test::AnalyticScene a = test::make_analytic_scene(12, 32, 24, /*transparent=*/true);
  TrainOptions options = small_options(400);
  options.target_samples_per_step = 1 << 16;  // as above
  // The space around the sphere empties once the occupancy grid culls it (its values decay by
  // 0.95 per update): an earlier first update and updates every 4 steps instead of 256 and 16
  // keep the test short.
  options.occupancy_warmup_steps = 64;
  options.occupancy_interval = 4;
  Trainer trainer(a.scene, adf::test::trainable_test_config(), options);
  trainer.train();
  trainer.model().background = Eigen::Vector3f::Zero();
  const RenderModel model = RenderModel::borrow(trainer.model());
  double sum = 0.0;
  for (size_t v = 0; v < a.scene.views.size(); ++v) {
    Image8 truth = a.scene.images[v];  // over white -> over black: c - (1 - alpha) * 1
    for (size_t p = 0; p < a.scene.alpha[v].size(); ++p)
      for (int ch = 0; ch < 3; ++ch) {
        const int over_white = truth.rgb[3 * p + static_cast<size_t>(ch)];
        truth.rgb[3 * p + static_cast<size_t>(ch)] =
            static_cast<std::uint8_t>(std::max(0, over_white - (255 - a.scene.alpha[v][p])));
      }
    const RenderedView r =
        render_view(model, a.scene.camera_of(static_cast<int>(v)), a.scene.views[v].cam_from_world);
    sum += psnr(r.rgb, truth);
  }
  // 25 dB: about 32 dB are reached after 1200 steps; a fixed white background instead leaves the
  // space around the sphere white (opacity ~1 on transparent pixels: ~2 dB over black), and a
  // wrongly re-composited target leaves haze (below 15 dB).
  EXPECT_GT(sum / static_cast<double>(a.scene.views.size()), 25.0);
}

TEST(Trainer, SameSeedAndThreadsGiveTheSameLossCurve) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const test::AnalyticScene a = test::make_analytic_scene(6, 32, 24);
  auto run = [&] {
    Trainer t(a.scene, adf::test::trainable_test_config(), small_options(20));
    return t.train().loss_curve;
  };
  const std::vector<double> first = run(), second = run();
  ASSERT_EQ(first.size(), 20u);
  EXPECT_EQ(first, second);  // bit-identical: fixed chunks, fixed-order reduction
}

// Flat grey photos give the field no depth cue; sparse points on the sphere (as COLMAP's
// tracks) do. With the point-depth loss the midpoint depth at the points' projections lands on
// the sphere; without it, it does not: the loss reaches the densities through the training rays.
TEST(Trainer, PointDepthPutsTheSurfaceAtTheSparsePoints) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  test::AnalyticScene a = test::make_analytic_scene(8, 32, 24);
  for (Image8& img : a.scene.images) std::fill(img.rgb.begin(), img.rgb.end(), std::uint8_t{128});
  // 400 points on the sphere (a Fibonacci lattice), each seen by the views it faces.
  for (int i = 0; i < 400; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / 400.0, phi = 2.39996323 * i;
    const Eigen::Vector3d n(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
    std::vector<int> views;
    for (int v = 0; v < static_cast<int>(a.scene.views.size()); ++v) {
      const Eigen::Vector3d centre = a.scene.views[static_cast<size_t>(v)].cam_from_world.inverse().translation;
      if (n.dot(centre - a.radius * n) > 0.3 * (centre - a.radius * n).norm()) views.push_back(v);
    }
    a.scene.points.push_back(a.radius * n);
    a.scene.point_views.push_back(views);
  }
  const auto median_relative_depth_error = [&](float point_depth_weight) {
    TrainOptions options = small_options(200);
    options.point_depth_weight = point_depth_weight;
    options.point_ray_share = 0.25f;
    Trainer trainer(a.scene, adf::test::trainable_test_config(), options);
    EXPECT_GT(trainer.point_observations(), 400);
    trainer.train();
    const RenderModel model = RenderModel::borrow(trainer.model());
    std::vector<double> errors;
    for (size_t v = 0; v < a.scene.views.size(); ++v) {
      const Camera& cam = a.scene.camera_of(static_cast<int>(v));
      const RenderedView r = render_view(model, cam, a.scene.views[v].cam_from_world);
      for (size_t p = 0; p < a.scene.points.size(); ++p) {
        const auto& seen = a.scene.point_views[p];
        if (std::find(seen.begin(), seen.end(), static_cast<int>(v)) == seen.end()) continue;
        const Eigen::Vector3d x_cam = a.scene.views[v].cam_from_world * a.scene.points[p];
        const Eigen::Vector2d px = cam.project(x_cam);
        const double depth = r.depth_z.at(static_cast<int>(px.x()), static_cast<int>(px.y()));
        errors.push_back(std::abs(depth - x_cam.z()) / x_cam.z());
      }
    }
    std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2), errors.end());
    return errors[errors.size() / 2];
  };
  // Measured 0.5% with the loss and 14% without (200 steps, seed 7). 3%: the sphere's depth
  // varies by up to ~1% across the pixel whose depth stands for the point's, plus the surface's
  // sample spacing; 8%: without the loss the grey is painted wherever the rays happen to grow it.
  EXPECT_LT(median_relative_depth_error(1.0f), 0.03);
  EXPECT_GT(median_relative_depth_error(0.0f), 0.08);
}

TEST(Trainer, CheckpointRoundTripRendersIdenticalImages) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const test::AnalyticScene a = test::make_analytic_scene(6, 32, 24);
  Trainer trainer(a.scene, adf::test::trainable_test_config(), small_options(40));
  trainer.train();
  const auto dir = test::temp_dir("model");
  save_model(dir, trainer.model());
  const Model loaded = load_model(dir);
  EXPECT_EQ(loaded.steps, 40);
  EXPECT_EQ(loaded.views.size(), a.scene.views.size());
  const RenderedView r0 =
      render_view(RenderModel::borrow(trainer.model()), a.scene.cameras[0], a.scene.views[1].cam_from_world);
  const RenderedView r1 =
      render_view(RenderModel::borrow(loaded), a.scene.cameras[0], a.scene.views[1].cam_from_world);
  EXPECT_EQ(r0.rgb.rgb, r1.rgb.rgb);
  EXPECT_EQ(r0.depth_z.data, r1.depth_z.data);
}

// The grid hash is part of the model: a model trained with Xor loads as Xor and renders the same;
// a checkpoint from before the field existed (no "grid_hash") is read as Xor, what it was
// trained with; an unknown value is an error naming the field.
TEST(Trainer, CheckpointKeepsTheGridHash) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const test::AnalyticScene a = test::make_analytic_scene(6, 32, 24);
  FieldConfig config = adf::test::trainable_test_config();
  config.hash = GridHash::Xor;
  Trainer trainer(a.scene, config, small_options(20));
  trainer.train();
  const auto dir = test::temp_dir("model_hash");
  save_model(dir, trainer.model());
  const Model loaded = load_model(dir);
  EXPECT_EQ(loaded.field.config().hash, GridHash::Xor);
  const RenderedView r0 =
      render_view(RenderModel::borrow(trainer.model()), a.scene.cameras[0], a.scene.views[2].cam_from_world);
  EXPECT_EQ(
      r0.rgb.rgb,
      render_view(RenderModel::borrow(loaded), a.scene.cameras[0], a.scene.views[2].cam_from_world).rgb.rgb);

  const auto path = dir / "model.adf";
  const auto rewrite = [&](const std::function<void(nlohmann::json&)>& edit) {
    CheckpointFile file = read_checkpoint_file(path);
    nlohmann::json h = nlohmann::json::parse(file.header_json);
    edit(h);
    file.header_json = h.dump();
    write_checkpoint_file(path, file);
  };
  rewrite([](nlohmann::json& h) { h["field"].erase("grid_hash"); });
  EXPECT_EQ(load_model(dir).field.config().hash, GridHash::Xor);
  rewrite([](nlohmann::json& h) { h["field"]["grid_hash"] = "add_x"; });
  EXPECT_EQ(load_model(dir).field.config().hash, GridHash::AddX);
  rewrite([](nlohmann::json& h) { h["field"]["grid_hash"] = "sum"; });
  try {
    load_model(dir);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("field.grid_hash"), std::string::npos) << e.what();
  }
}

TEST(Trainer, BadModelFoldersAreClearErrors) {
  const auto dir = test::temp_dir("empty");
  EXPECT_THROW(load_model(dir), InputError);
  EXPECT_THROW(load_model(dir / "absent"), InputError);
}

}  // namespace
}  // namespace adf::field
