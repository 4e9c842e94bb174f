#include "job_options.h"

#include <map>

#include "render_options.h"

namespace adf::cli {
namespace {
// Shows the option's default in --help.
void show_default(CLI::Option* o) { o->capture_default_str(); }
}  // namespace

using app::Matcher;
using app::PoseJob;
using app::RunJob;
using app::TrainJob;

OptionSchema<field::StopRuleOptions> stop_rule_option_schema() {
  OptionSchema<field::StopRuleOptions> s;
  s.flag("!--no-stop-rule", ADF_FIELD(enabled),
         "Train for the whole --minutes budget (default: stop earlier once the yardstick has plateaued)");
  s.value("--stop-min-gain", ADF_FIELD(min_gain_db), "Plateau: less gain than this (dB) over the latest third of the training time",
          show_default);
  s.value("--stop-min-minutes", ADF_FIELD(min_minutes), "Never stop at a plateau before this many minutes", show_default);
  s.value("--stop-check-minutes", ADF_FIELD(check_minutes), "Minutes between readings of the yardstick", show_default);
  return s;
}

OptionSchema<TrainJob> train_option_schema() {
  OptionSchema<TrainJob> s;
  s.value("--steps", ADF_FIELD(train.steps), "Optimiser steps (instead of --minutes)")
      .forward_if([](const TrainJob& j) { return j.train.steps > 0; });
  s.value("--minutes", ADF_FIELD(train.minutes), "Wall-clock training budget")
      .forward_if([](const TrainJob& j) { return j.train.steps == 0; });
  s.value("--downscale", ADF_FIELD(downscale),
          "Integer image downscale, or auto: the smallest that leaves at most " +
              std::to_string(app::kAutoDownscalePixels) + " pixels a view (1920x1080 -> 4, 800x533 -> 2)",
          [](CLI::Option* o) {
            o->transform(CLI::Transformer(std::map<std::string, int>{{"auto", 0}}))->check(CLI::NonNegativeNumber);
            o->default_str("auto");
          });
  s.flag("--skip-missing-images", ADF_FIELD(skip_missing), "Drop views whose image file is missing");
  s.value("--holdout", ADF_FIELD(train.holdout), "Keep every K-th view out of training and report test PSNR (0: none)");
  s.value("--holdout-pairs", ADF_FIELD(train.holdout_pairs),
          "Keep two neighbouring photos out of every K (capture order) for adf validate (0: none)");
  s.value("--batch-samples", ADF_FIELD(train.target_samples_per_step), "Target training samples per step");
  s.value("--distortion", ADF_FIELD(train.distortion_weight), "Distortion-loss weight (mip-NeRF 360), 0 = off", show_default);
  s.value("--point-depth", ADF_FIELD(train.point_depth_weight),
          "Sparse-point depth-loss weight (COLMAP points with tracks), 0 = off", show_default);
  s.value("--levels", ADF_FIELD(field.n_levels), "Hash-grid levels");
  s.value("--log2-table", ADF_FIELD(field.log2_hashmap_size), "log2 of the hash-table size per level");
  s.value("--lr", ADF_FIELD(train.adam.learning_rate), "Adam learning rate", show_default);
  s.value("--lr-decay-start", ADF_FIELD(train.adam.decay_start), "Step from which the learning rate decays", show_default);
  s.value("--lr-decay-interval", ADF_FIELD(train.adam.decay_interval),
          "Steps between learning-rate decays (0: no decay)", show_default);
  s.value("--lr-decay-base", ADF_FIELD(train.adam.decay_base), "Learning-rate factor at each decay", show_default);
  s.value("--occupancy-warmup", ADF_FIELD(train.occupancy_warmup_steps),
          "Steps before the first occupancy-grid update (until then every cell is marched)", show_default);
  s.flag("!--fixed-background", ADF_FIELD(train.random_background),
         "RGBA images: composite over the fixed background colour (default: a random colour per ray)");
  s.flag("--fp32-training", ADF_FIELD(train.fp32_mlp),
         "Train the MLPs in fp32 (default: bf16 with fp32 sums where the CPU has AVX512-BF16)");
  s.include(stop_rule_option_schema(), ADF_FIELD(train.stop));
  return s;
}
void add_train_options(CLI::App& cmd, TrainJob& job) {
  const OptionSchema<TrainJob>::Declared declared = train_option_schema().add_to(cmd, job);
  declared.at("--steps")->excludes(declared.at("--minutes"));
}

OptionSchema<PoseJob> pose_option_schema(const std::string& prefix) {
  const std::map<std::string, Matcher> matchers = {
      {"auto", Matcher::Auto},
      {"sequential", Matcher::Sequential},
      {"exhaustive", Matcher::Exhaustive},
      {"vocab-tree", Matcher::VocabTree}};
  OptionSchema<PoseJob> s;
  s.choice("--matcher", ADF_FIELD(matcher), matchers,
           prefix + "auto (sequential for many photos named as video frames, vocab-tree for " +
               std::to_string(app::kVocabTreeMinPhotos) + " or more other photos, else exhaustive), sequential, "
               "exhaustive, vocab-tree");
  s.value("--camera-model", ADF_FIELD(camera_model),
          prefix + "COLMAP camera model shared by all photos: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, "
                   "OPENCV, FULL_OPENCV, OPENCV_FISHEYE");
  s.value("--max-image-size", ADF_FIELD(max_image_size),
          prefix + "Extract features on photos resized to this longest side in pixels (0: COLMAP's 3200)",
          show_default);
  s.value("--min-inliers", ADF_FIELD(min_inliers),
          prefix + "Fewest 2D-3D inliers to register a photo, twice that for the first pair (0: COLMAP's 30 and "
                   "100; ~15 for small, weakly textured photos)");
  s.value("--min-registered", ADF_FIELD(min_registered),
          prefix + "Fewest photos that must register, as a fraction; fewer is an error, more but not all a warning");
  s.value("--first-octave", ADF_FIELD(first_octave),
          prefix + "SIFT's first octave: -1 upsamples each photo 2x first (COLMAP's default), 0 native size, auto 0 "
                   "for photos of at least " + std::to_string(app::kFirstOctaveAutoMinSide) +
              " pixels (after --max-image-size), else -1",
          [](CLI::Option* o) {
            o->transform(CLI::Transformer(std::map<std::string, int>{{"auto", app::kFirstOctaveAuto}}));
            o->default_str("auto");
          });
  s.value("--max-features", ADF_FIELD(max_features), prefix + "SIFT features per photo at most", show_default);
  s.value("--overlap", ADF_FIELD(overlap), prefix + "Sequential matching: each photo with this many following ones (COLMAP: 10)",
          show_default);
  s.value("--vocab-tree-images", ADF_FIELD(vocab_tree_images),
          prefix + "Vocabulary-tree matching: each photo with this many that look most like it (COLMAP: 100)",
          show_default);
  s.flag("!--no-quadratic-overlap", ADF_FIELD(quadratic_overlap),
         prefix + "Sequential matching: no extra pairs 2^k photos apart for k < --overlap (8, 16, 32 with 6)");
  s.value("--ba-global-ratio", ADF_FIELD(ba_global_ratio),
          prefix + "Mapping: global bundle adjustment each time the model grows by this factor (COLMAP: 1.1)",
          show_default);
  s.value("--ba-global-iterations", ADF_FIELD(ba_global_iterations),
          prefix + "Mapping: iterations of a global bundle adjustment at most (COLMAP: 50)", show_default);
  return s;
}

OptionSchema<bake::BakeOptions> bake_option_schema() {
  OptionSchema<bake::BakeOptions> s;
  s.value("--pairs", ADF_FIELD(pairs), "Number of sampled pose pairs (a scene's, in adf run and adf batch)");
  s.value("--seed", ADF_FIELD(seed), "Random seed: pairs and foreground (and training, in adf run and adf batch)");
  s.value("--foreground", ADF_FIELD(bake.num_foreground), "Moving foreground pieces per pair (0: none)");
  s.value("--width", ADF_FIELD(width), "Output width (0: training resolution)");
  s.value("--height", ADF_FIELD(height), "Output height (0: training resolution)");
  add_bake_render_options(s);
  s.choice("--textures", ADF_FIELD(textures), bake::texture_choices(),
           "Foreground textures: photos (the training photos) | renders (of the training views) | auto "
           "(photos when found; default)");
  s.value("--pairs-in-flight", ADF_FIELD(pairs_in_flight),
          "Pairs baked at once (the dataset does not depend on it, memory grows with it)");
  s.flag("--stereo", ADF_FIELD(stereo.enabled),
         "Bake rectified stereo samples (KITTI 2015 stereo layout, disparities) instead of flow pairs; no foreground");
  s.value("--baseline", ADF_FIELD(stereo.baseline),
          "--stereo: baseline range MIN:MAX in input units, or MINr:MAXr in camera radii", show_default);
  return s;
}

void add_pairs_file_option(CLI::App& cmd, std::string& pairs_file) {
  cmd.add_option("--pairs-file", pairs_file, "JSON pairs: [{\"i\":3,\"j\":7}] or {cam_from_world_i, cam_from_world_j}");
}

OptionSchema<RunJob> run_option_schema() {
  OptionSchema<RunJob> s;
  s.include(train_option_schema(), ADF_FIELD(train));
  s.flag("!--no-validate", ADF_FIELD(validate), "No held-out pairs and no validation of the labels on them");
  s.value("--threads", ADF_FIELD(threads), "Worker threads of every stage (0: all cores)");
  s.value("--mesh-resolution", ADF_FIELD(mesh_resolution), "Mesh extraction lattice cells across the box");
  s.value("--mesh-threshold", ADF_FIELD(mesh_threshold), "Mesh extraction iso level on density");
  s.flag("!--mesh-no-color", ADF_FIELD(mesh_colors), "Mesh without vertex colours (the bake does not use them)");
  s.include(pose_option_schema("Photo folders: "), ADF_FIELD(pose));
  s.include(bake_option_schema(), ADF_FIELD(bake));
  return s;
}
void add_run_options(CLI::App& cmd, RunJob& job) {
  OptionSchema<RunJob>::Declared declared = run_option_schema().add_to(cmd, job);
  declared.at("--steps")->excludes(declared.at("--minutes"));
}

std::vector<std::string> run_arguments(const RunJob& job) { return run_option_schema().arguments(job); }

void add_validate_options(CLI::App& cmd, validate::ValidationOptions& o) {
  cmd.add_option("--pairs", o.max_pairs, "Validate the first N held-out pairs (0: all; default)");
  cmd.add_option("--width", o.width, "Output width (default: the training resolution)");
  cmd.add_option("--height", o.height, "Output height (default: the training resolution)");
  OptionSchema<validate::ValidationOptions> render_options;
  add_bake_render_options(render_options);
  render_options.add_to(cmd, o);
}

}  // namespace adf::cli
