// adf validate's library entry on a real (tiny) model: a synthetic scene written to disk, trained
// for a few steps with held-out pairs; the mechanics (pairs, photos, files, errors), not the
// labels' quality (pair_validation_test.cpp checks the scoring against exact truth).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>

#include "adf/core/error.h"
#include "adf/core/scene.h"
#include "adf/field/trainer.h"
#include "adf/synth/synth_writer.h"
#include "adf/validate/validation.h"
#include "adf/validate/validation_io.h"
#include "support/test_support.h"

namespace adf::validate {
namespace {

namespace fs = std::filesystem;

struct TinyRun {
  fs::path scene_dir, model_dir;
  field::Model model;
};

const TinyRun& tiny_run() {
  static const TinyRun run = [] {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    TinyRun r;
    r.scene_dir = test::temp_dir("validate_scene");
    SynthOptions so;
    so.views = 24, so.width = 80, so.height = 60, so.samples = 2;
    write_synth_scene(r.scene_dir, so);
    const Scene scene = load_scene(r.scene_dir);
    field::FieldConfig c;
    c.n_levels = 8, c.log2_hashmap_size = 14, c.finest_resolution_base = 128.0;
    field::TrainOptions o;
    o.steps = 60, o.target_samples_per_step = 1 << 13, o.threads = 2, o.seed = 5;
    o.holdout_pairs = 8;
    // An early, frequent occupancy update empties the grid around the room's surfaces, so that
    // the renders march a few samples a ray instead of the untrained grid's every cell.
    o.occupancy_warmup_steps = 16;
    o.occupancy_interval = 16;
    field::Trainer trainer(scene, c, o);
    trainer.train();
    r.model = trainer.model();
    r.model_dir = test::temp_dir("validate_model");
    field::save_model(r.model_dir, r.model);
    return r;
  }();
  return run;
}

TEST(ValidateModel, ValidatesEveryHeldOutPairAndWritesItsFiles) {
  const TinyRun& run = tiny_run();
  ASSERT_EQ(run.model.holdout_pairs.size(), 3u);  // blocks [0, 8), [8, 16), [16, 24)
  ValidationOptions o;
  o.renderer = bake::RendererChoice::Field;
  const ValidationReport report = validate_model(run.model, run.model_dir, nullptr, o);
  ASSERT_EQ(report.pairs.size(), 3u);
  EXPECT_EQ(report.renderer, "field");
  for (const PairValidation& p : report.pairs) {
    EXPECT_EQ(p.width, 80);
    EXPECT_EQ(p.height, 60);
    EXPECT_EQ(p.metrics.pixels, 80u * 60u);
    EXPECT_TRUE(std::isfinite(p.metrics.psnr));
    EXPECT_TRUE(std::isfinite(p.metrics.warp_error_zero_flow) || p.metrics.evaluated == 0);
    EXPECT_GT(p.baseline, 0.0);
    EXPECT_EQ(p.name_i, run.model.views[static_cast<size_t>(p.view_i)].name);
  }
  size_t pixels = 0;
  for (const PairValidation& p : report.pairs) pixels += p.metrics.pixels;
  EXPECT_EQ(report.overall.pixels, pixels);

  const fs::path out = test::temp_dir("validate_out");
  write_validation(out, report);
  const ValidationReport back = read_validation(validation_json_path(out));
  ASSERT_EQ(back.pairs.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    const PairImageFiles f = pair_image_files(back.pairs[k].index);
    for (const std::string& file : {f.real_i, f.render_i, f.real_j_warped, f.error, f.valid})
      EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  // --pairs 1 validates the first pair only, with the same figures as before.
  o.max_pairs = 1;
  const ValidationReport first = validate_model(run.model, run.model_dir, nullptr, o);
  ASSERT_EQ(first.pairs.size(), 1u);
  EXPECT_EQ(first.pairs[0].metrics.valid, report.pairs[0].metrics.valid);
  EXPECT_EQ(first.pairs[0].metrics.psnr, report.pairs[0].metrics.psnr);
}

std::string error_of(const field::Model& model, const fs::path& model_dir) {
  try {
    ValidationOptions o;
    o.renderer = bake::RendererChoice::Field;
    validate_model(model, model_dir, nullptr, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ValidateModel, ClearErrorsWithoutPairsOrPhotos) {
  const TinyRun& run = tiny_run();
  field::Model no_pairs = run.model;
  no_pairs.holdout_pairs.clear();
  const std::string e1 = error_of(no_pairs, run.model_dir);
  EXPECT_NE(e1.find("holdout_pairs"), std::string::npos) << e1;
  EXPECT_NE(e1.find("--holdout-pairs"), std::string::npos) << e1;

  // A held-out photo moved away: the error names it.
  const field::ModelView& view = run.model.views[static_cast<size_t>(run.model.holdout_pairs[1].j)];
  const fs::path photo = run.scene_dir / view.name;
  ASSERT_TRUE(fs::exists(photo)) << photo;
  const fs::path moved = photo.string() + ".away";
  fs::rename(photo, moved);
  const std::string e2 = error_of(run.model, run.model_dir);
  fs::rename(moved, photo);
  EXPECT_NE(e2.find(view.name), std::string::npos) << e2;
  EXPECT_NE(e2.find("does not exist"), std::string::npos) << e2;

  ValidationOptions bad;
  bad.bake.num_foreground = 2;
  EXPECT_THROW(bad.check(), InputError);
  bad = ValidationOptions();
  bad.width = 64;  // without a height
  EXPECT_THROW(bad.check(), InputError);
}

}  // namespace
}  // namespace adf::validate
