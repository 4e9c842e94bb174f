// Foreground texture sources: the training photos found through the model's scene, their
// resampling, and the bake's choice between photos and renders.
#include "adf/bake/texture_source.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <nlohmann/json.hpp>

#include "adf/bake/dataset_writer.h"
#include "adf/bake/pair_job.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/transforms_json.h"
#include "bake_test_model.h"
#include "support/test_support.h"

namespace adf::bake {
namespace {

namespace fs = std::filesystem;

// The tiny model with its scene on disk: the analytic scene's images as PNGs beside a
// transforms.json, and the model's view names as that file spells them.
field::Model model_with_photos(const fs::path& dir) {
  test::AnalyticScene a = test::make_analytic_scene(6, 32, 24);
  fs::create_directories(dir / "images");
  for (size_t v = 0; v < a.scene.views.size(); ++v) {
    a.scene.views[v].image_path = dir / "images" / (a.scene.views[v].name + ".png");
    write_png(a.scene.views[v].image_path, a.scene.images[v]);
  }
  write_transforms_json(dir / "transforms.json", a.scene);
  SceneLoadOptions o;
  o.load_images = false;
  const Scene written = load_scene(dir, o);
  field::Model model = test::tiny_bake_model();
  EXPECT_EQ(written.views.size(), model.views.size());
  for (size_t v = 0; v < model.views.size(); ++v) model.views[v].name = written.views[v].name;
  model.scene_source = dir.string();
  return model;
}

TEST(TextureSource, ResampleKeepsConstantsAndAveragesBoxes) {
  Image8 flat(40, 30);
  for (auto& c : flat.rgb) c = 77;
  const Image8 small = resample_image(flat, 13, 7);
  ASSERT_EQ(small.width, 13);
  ASSERT_EQ(small.height, 7);
  for (auto c : small.rgb) EXPECT_EQ(c, 77);
  // A 2x downscale is the box average of each 2 x 2 block (exact: integer means).
  Image8 checker(4, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c) checker.pixel(x, y)[c] = static_cast<std::uint8_t>((x + y) % 2 ? 200 : 100);
  const Image8 half = resample_image(checker, 2, 1);
  for (auto c : half.rgb) EXPECT_EQ(c, 150);
  // The same size is a copy; upsampling interpolates between the source pixel centres.
  EXPECT_EQ(resample_image(checker, 4, 2).rgb, checker.rgb);
  Image8 ramp(2, 1);
  ramp.pixel(0, 0)[0] = 0, ramp.pixel(1, 0)[0] = 100;
  const Image8 up = resample_image(ramp, 4, 1);  // centres at 0.25, 0.75, 1.25, 1.75 source px
  EXPECT_EQ(up.pixel(0, 0)[0], 0);               // clamped to the first centre
  EXPECT_EQ(up.pixel(1, 0)[0], 25);
  EXPECT_EQ(up.pixel(2, 0)[0], 75);
  EXPECT_EQ(up.pixel(3, 0)[0], 100);
}

TEST(TextureSource, FindsTheTrainingPhotosThroughTheModelsScene) {
  const fs::path dir = test::temp_dir("texture_photos");
  const field::Model model = model_with_photos(dir);
  std::string why;
  const auto photos = find_training_photos(model, why);
  ASSERT_TRUE(photos.has_value()) << why;
  ASSERT_EQ(photos->size(), model.views.size());
  EXPECT_EQ(fs::canonical((*photos)[2]), fs::canonical(dir / "images" / "view_2.png"));

  // A photo gone, a view not in the scene, no scene: not found, and why.
  fs::remove(dir / "images" / "view_4.png");
  EXPECT_FALSE(find_training_photos(model, why).has_value());
  EXPECT_NE(why.find("view_4.png"), std::string::npos) << why;
  field::Model renamed = model;
  renamed.views[1].name = "elsewhere.png";
  EXPECT_FALSE(find_training_photos(renamed, why).has_value());
  EXPECT_NE(why.find("elsewhere.png"), std::string::npos) << why;
  EXPECT_FALSE(find_training_photos(test::tiny_bake_model(), why).has_value());  // an in-memory scene
}

TEST(TextureSource, PairJobsTextureIsTheResampledPhoto) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const fs::path dir = test::temp_dir("texture_jobs");
  const field::Model model = model_with_photos(dir);
  std::string why;
  const auto photos = find_training_photos(model, why);
  ASSERT_TRUE(photos.has_value()) << why;
  const field::RenderModel render = field::RenderModel::borrow(model);
  const PairRenderer renderer(render);
  PairJobs jobs(renderer, 5, 2, *photos);
  const Camera camera = bake_camera(model.cameras[0], 40, 30);
  const PairJob job = jobs.make(0, camera, PosePair{});
  ASSERT_NE(job.texture, nullptr);
  ASSERT_GE(job.texture_view, 0);
  EXPECT_EQ(job.texture->rgb, photo_texture((*photos)[static_cast<size_t>(job.texture_view)], 20, 15).rgb);
  EXPECT_TRUE(jobs.uses_photos());
}

TEST(TextureSource, BakeRecordsItsTexturesAndPhotosModeNeedsThePhotos) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const fs::path dir = test::temp_dir("texture_bake");
  const field::Model model = model_with_photos(dir / "scene");
  BakeOptions o;
  o.pairs = 1;
  o.textures = TextureChoice::Photos;
  const BakeSummary s = bake_dataset(model, "tiny-model", dir / "photos", o);
  EXPECT_TRUE(s.photo_textures);
  const auto manifest = nlohmann::json::parse(read_text_file(dir / "photos" / "manifest.json"));
  EXPECT_EQ(manifest["foreground_textures"], "photos");
  EXPECT_EQ(manifest["pairs"][0]["foreground_texture"]["source"], "photo");

  // The tiny model's own scene is in memory: auto falls back to renders and says why; photos
  // is an error naming the model.
  o.textures = TextureChoice::Auto;
  const BakeSummary r = bake_dataset(test::tiny_bake_model(), "tiny-model", dir / "auto", o);
  EXPECT_FALSE(r.photo_textures);
  EXPECT_FALSE(r.textures_note.empty());
  EXPECT_EQ(nlohmann::json::parse(read_text_file(dir / "auto" / "manifest.json"))["foreground_textures"],
            "renders");
  o.textures = TextureChoice::Photos;
  try {
    bake_dataset(test::tiny_bake_model(), "tiny-model", dir / "error", o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tiny-model"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--textures photos"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace adf::bake
