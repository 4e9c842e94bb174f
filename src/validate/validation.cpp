#include "adf/validate/validation.h"

#include <chrono>
#include <map>
#include <utility>

#include "adf/core/error.h"
#include "adf/core/scene.h"
#include "adf/core/undistort.h"
#include "adf/field/render_model.h"
#include "adf/field/render_occupancy.h"

namespace adf::validate {
namespace {

namespace fs = std::filesystem;

// The photo files of the model's views by view index (empty path: not needed), found through
// the scene the model was trained on.
std::vector<fs::path> held_out_photos(const field::Model& model, const fs::path& model_dir,
                                      const std::vector<field::HoldoutPair>& pairs) {
  if (model.scene_source.empty())
    throw_input_error(model_dir.string(), "scene_source", "the model records no scene to find its photos in");
  SceneLoadOptions load;
  load.load_images = false;
  load.missing_images = MissingImages::Ignore;
  const Scene scene = load_scene(model.scene_source, load);
  std::map<std::string, fs::path> by_name;
  for (const View& v : scene.views) by_name.emplace(v.name, v.image_path);
  std::vector<fs::path> photos(model.views.size());
  for (const field::HoldoutPair& p : pairs)
    for (int v : {p.i, p.j}) {
      const field::ModelView& mv = model.views[static_cast<size_t>(v)];
      if (!mv.holdout)
        throw_input_error(model_dir.string(), "holdout_pairs",
                          "view " + mv.name + " of a held-out pair was trained on (a corrupt model?)");
      const auto it = by_name.find(mv.name);
      if (it == by_name.end())
        throw_input_error(model.scene_source, mv.name, "held-out view of " + model_dir.string() + " is not in the scene");
      std::error_code ec;
      if (!fs::is_regular_file(it->second, ec))
        throw_input_error(it->second.string(), "photo",
                          "held-out photo " + mv.name + " does not exist (adf validate needs the real photos)");
      photos[static_cast<size_t>(v)] = it->second;
    }
  return photos;
}

}  // namespace

ValidationOptions::ValidationOptions() { bake.num_foreground = 0; }

void ValidationOptions::check() const {
  if (max_pairs < 0) throw_input_error("validate options", "--pairs", "expected >= 0 (0: every held-out pair)");
  if (width < 0 || height < 0 || (width > 0) != (height > 0) || width > 16384 || height > 16384)
    throw_input_error("validate options", "--width/--height", "expected both > 0 (at most 16384) or both unset");
  if (bake.num_foreground != 0)
    throw_input_error("validate options", "foreground", "validation bakes no foreground pieces");
  bake.check();
  hybrid.render.check();
  hybrid.occlusion.check();
  field::check_occupancy_refine(occupancy_refine, "validate options");
  classical.check();
}

PairValidation validate_pair(const bake::PairRenderer& renderer, const Image8& photo_i, const Camera& photo_camera_i,
                             const Image8& photo_j, const Camera& photo_camera_j, const Camera& camera_i,
                             const Camera& camera_j, const Rigid3d& cam_from_world_i, const Rigid3d& cam_from_world_j,
                             const ValidationOptions& options) {
  if (camera_i.width != camera_j.width || camera_i.height != camera_j.height)
    throw_input_error("adf validate", "cameras", "both frames of a pair are baked at one size");
  bake::PosePair pose;
  pose.cam_from_world_i = cam_from_world_i;
  pose.cam_from_world_j = cam_from_world_j;
  Pcg32 unused_rng(0, 0);  // no foreground: bake_pair draws nothing
  const bake::BakedPair baked =
      bake::bake_pair(renderer, camera_i, camera_j, pose, Image8(), unused_rng, options.bake);
  const UndistortedImage real_i = undistort_to_pinhole(photo_i, photo_camera_i, camera_i);
  const UndistortedImage real_j = undistort_to_pinhole(photo_j, photo_camera_j, camera_j);
  const ClassicalFlow classical = classical_flow(real_i.rgb, real_j.rgb, options.classical);
  PairInputs in;
  in.real_i = &real_i.rgb;
  in.inside_i = real_i.inside;
  in.real_j = &real_j.rgb;
  in.inside_j = real_j.inside;
  in.render_i = &baked.frame_i;
  in.labels = &baked.flow;
  in.classical = &classical;
  PairScore score = score_pair(in);
  PairValidation out;
  out.width = camera_i.width, out.height = camera_i.height;
  out.baseline = (camera_center(cam_from_world_i) - camera_center(cam_from_world_j)).norm();
  out.metrics = metrics_from_sums(score.sums);
  out.sums = std::move(score.sums);
  out.images = std::move(score.images);
  out.images.render_i = baked.frame_i;
  return out;
}

ValidationReport validate_model(field::Model trained, const fs::path& model_dir,
                                const TriangleMesh* mesh_world, const ValidationOptions& options,
                                const std::function<void(const ValidationProgress&)>& progress) {
  options.check();
  const auto start = std::chrono::steady_clock::now();
  if (trained.holdout_pairs.empty())
    throw_input_error(model_dir.string(), "holdout_pairs",
                      "the model holds no held-out pairs to validate (train it with --holdout-pairs K; adf run "
                      "holds them out by default)");
  std::vector<field::HoldoutPair> pairs = trained.holdout_pairs;
  if (options.max_pairs > 0 && static_cast<int>(pairs.size()) > options.max_pairs)
    pairs.resize(static_cast<size_t>(options.max_pairs));
  const std::vector<fs::path> photos = held_out_photos(trained, model_dir, pairs);

  // As adf bake: the renderers read the trained model prepared for rendering.
  const field::RenderModel render(
      std::move(trained), {.occupancy_refine = options.occupancy_refine, .fp32_mlp = options.fp32_mlp});
  const field::Model& model = render.model();
  const bake::PairRenderer renderer =
      bake::make_pair_renderer(render, mesh_world, options.renderer, model_dir.string(), options.hybrid);

  ValidationReport report;
  report.model = model_dir.string();
  report.scene = model.scene_source;
  report.renderer = bake::renderer_name(renderer.kind());
  report.mlp_precision = render.mlp_precision();
  report.options = options;
  ValidationSums pooled;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const field::HoldoutPair& hp = pairs[k];
    const field::ModelView& vi = model.views[static_cast<size_t>(hp.i)];
    const field::ModelView& vj = model.views[static_cast<size_t>(hp.j)];
    const Camera& model_cam_i = model.cameras[static_cast<size_t>(vi.camera_index)];
    const Camera& model_cam_j = model.cameras[static_cast<size_t>(vj.camera_index)];
    const int w = options.width > 0 ? options.width : model_cam_i.width;
    const int h = options.height > 0 ? options.height : model_cam_i.height;
    const auto photo_and_camera = [&](int view, const Camera& model_cam) {
      const fs::path& path = photos[static_cast<size_t>(view)];
      Image8 photo = read_image_rgb8(path);
      const int d = model.downscale;
      if (photo.width / d != model_cam.width || photo.height / d != model_cam.height)
        throw_input_error(path.string(), "size",
                          "expected a " + std::to_string(model_cam.width * d) + "x" +
                              std::to_string(model_cam.height * d) + " photo (the model's camera at downscale " +
                              std::to_string(d) + "), got " + std::to_string(photo.width) + "x" +
                              std::to_string(photo.height));
      const Camera cam = model_cam.upscaled(d, photo.width, photo.height);
      return std::make_pair(std::move(photo), cam);
    };
    const auto [photo_i, photo_cam_i] = photo_and_camera(hp.i, model_cam_i);
    const auto [photo_j, photo_cam_j] = photo_and_camera(hp.j, model_cam_j);
    PairValidation pv = validate_pair(renderer, photo_i, photo_cam_i, photo_j, photo_cam_j,
                                      bake::bake_camera(model_cam_i, w, h), bake::bake_camera(model_cam_j, w, h),
                                      vi.cam_from_world, vj.cam_from_world, options);
    pv.index = static_cast<int>(k);
    pv.view_i = hp.i, pv.view_j = hp.j;
    pv.name_i = vi.name, pv.name_j = vj.name;
    pv.photo_i = photos[static_cast<size_t>(hp.i)], pv.photo_j = photos[static_cast<size_t>(hp.j)];
    pv.consecutive = hp.consecutive;
    pv.estimated_motion_px = hp.motion_px;
    pooled.add(pv.sums);
    report.pairs.push_back(std::move(pv));
    if (progress)
      progress({static_cast<int>(k + 1), static_cast<int>(pairs.size()),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
  }
  report.overall = metrics_from_sums(pooled);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace adf::validate
