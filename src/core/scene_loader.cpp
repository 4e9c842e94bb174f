// load_scene: finds the scene's format from what the path holds, reads it, loads and checks the
// images, downscales the cameras and computes the normalisation.
#include <algorithm>
#include <exception>

#include "adf/core/colmap.h"
#include "adf/core/error.h"
#include "adf/core/normalization.h"
#include "adf/core/parallel.h"
#include "adf/core/scene.h"
#include "adf/core/transforms_json.h"

namespace adf {
namespace {

namespace fs = std::filesystem;

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// images/ in the model folder or up to three levels above it (capture/sparse/0 -> capture/images).
fs::path find_image_dir(const fs::path& model_dir) {
  fs::path dir = fs::absolute(model_dir).lexically_normal();
  if (!dir.has_filename()) dir = dir.parent_path();  // "sparse/0/" -> "sparse/0"
  std::string looked;
  for (int level = 0; level < 4 && !dir.empty(); ++level) {
    if (fs::is_directory(dir / "images")) return dir / "images";
    looked += (looked.empty() ? "" : ", ") + (dir / "images").string();
    if (dir == dir.parent_path()) break;
    dir = dir.parent_path();
  }
  throw_input_error(model_dir.string(), "", "expected an images/ folder beside or above the COLMAP model (looked for " + looked + ")");
}

Scene read_colmap_dir(const fs::path& model_dir, MissingImages missing) {
  return read_colmap_model(model_dir, find_image_dir(model_dir), missing);
}

Scene read_any(const fs::path& path, MissingImages missing) {
  if (!fs::exists(path)) throw_input_error(path.string(), "", "no such file or folder");
  if (fs::is_regular_file(path)) {
    if (path.extension() == ".json") return read_transforms_json(path, missing);
    if (path.stem() == "cameras" || path.stem() == "images" || path.stem() == "points3D")
      return read_colmap_dir(path.parent_path(), missing);
    throw_input_error(path.string(), "", "expected a transforms*.json file, a COLMAP model folder or a capture folder");
  }
  if (fs::is_regular_file(path / "transforms.json")) return read_transforms_json(path / "transforms.json", missing);
  for (const fs::path& model_dir : {path, path / "sparse" / "0", path / "sparse"}) {
    if (is_colmap_model_dir(model_dir)) return read_colmap_dir(model_dir, missing);
  }
  std::string json_files;
  for (const fs::directory_entry& e : fs::directory_iterator(path)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.starts_with("transforms") && e.path().extension() == ".json")
      json_files += (json_files.empty() ? "" : ", ") + name;
  }
  if (!json_files.empty())
    throw_input_error(path.string(), "", "no transforms.json here; pass one of " + json_files + " as the scene");
  throw_input_error(path.string(), "",
                    "expected transforms.json, a COLMAP model (cameras.{bin,txt} and images.{bin,txt}), sparse/0/ "
                    "or sparse/ in this folder");
}

// Decodes every view's image in parallel, after checking its size against its camera.
// The first failing view (in view order) reports its error.
void load_images(Scene& scene, const SceneLoadOptions& options) {
  std::vector<Image8>& images = scene.images;
  images.assign(scene.views.size(), Image8{});
  scene.alpha.assign(scene.views.size(), {});
  scene.background = options.background;
  std::vector<std::exception_ptr> errors(scene.views.size());
  ImageReadOptions read_options;
  read_options.background = options.background;
  read_options.downscale = options.downscale;
  parallel_for(0, static_cast<std::int64_t>(scene.views.size()), 1, [&](std::int64_t i) {
    const auto v = static_cast<std::size_t>(i);
    try {
      const View& view = scene.views[v];
      const Camera& camera = scene.cameras[static_cast<std::size_t>(view.camera_index)];
      const Eigen::Vector2i size = read_image_size(view.image_path);
      if (size.x() != camera.width || size.y() != camera.height)
        throw_input_error(view.image_path.string(), "size",
                          "expected " + size_text(camera.width, camera.height) + " (the w/h of its camera in " +
                              scene.source.string() + "), got " + size_text(size.x(), size.y()));
      images[v] = read_image_rgb8(view.image_path, read_options, scene.alpha[v]);
      const Camera scaled = camera.downscaled(options.downscale);
      ADF_CHECK(images[v].width == scaled.width && images[v].height == scaled.height,
                "downscaled image and downscaled camera disagree in size");
    } catch (...) {
      errors[v] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace

std::string_view scene_format_name(SceneFormat format) {
  switch (format) {
    case SceneFormat::TransformsJson: return "transforms.json";
    case SceneFormat::ColmapText: return "COLMAP text";
    case SceneFormat::ColmapBinary: return "COLMAP binary";
  }
  ADF_CHECK(false, "unknown SceneFormat");
  return "";
}

void SceneLoadOptions::check() const {
  if (downscale < 0 || (downscale == 0 && max_view_pixels < 1))
    throw_input_error("scene options", "downscale",
                      "expected an integer >= 1, got " + std::to_string(downscale) +
                          " (0, auto, needs max_view_pixels > 0)");
  if (!(background.minCoeff() >= 0.0f && background.maxCoeff() <= 1.0f))
    throw_input_error("scene options", "background", "expected RGB components in [0, 1]");
}

int smallest_downscale(int width, int height, long max_pixels) {
  int factor = 1;
  while (static_cast<long>(width / factor) * static_cast<long>(height / factor) > max_pixels) ++factor;
  return factor;
}

Scene load_scene(const fs::path& path, const SceneLoadOptions& options_in) {
  options_in.check();
  Scene scene = read_any(path, options_in.missing_images);
  SceneLoadOptions options = options_in;
  if (options.downscale == 0) {
    options.downscale = 1;
    for (const Camera& c : scene.cameras)
      options.downscale = std::max(options.downscale, smallest_downscale(c.width, c.height, options.max_view_pixels));
  }
  for (std::size_t i = 0; i < scene.cameras.size(); ++i) {
    const Camera scaled = scene.cameras[i].downscaled(options.downscale);
    if (scaled.width < 1 || scaled.height < 1)
      throw_input_error(scene.source.string(), "camera " + std::to_string(i),
                        "downscale " + std::to_string(options.downscale) + " leaves no pixel of its " +
                            size_text(scene.cameras[i].width, scene.cameras[i].height) + " images");
  }
  if (options.load_images) load_images(scene, options);
  for (Camera& camera : scene.cameras) camera = camera.downscaled(options.downscale);
  scene.downscale = options.downscale;
  scene.work_from_world = compute_work_from_world(scene);
  return scene;
}

}  // namespace adf
