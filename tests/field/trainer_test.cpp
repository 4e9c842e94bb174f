#include "adf/field/trainer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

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
