// Writing the transforms.json layout (the reader is in transforms_json.cpp).
#include <nlohmann/json.hpp>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/transforms_json.h"

namespace adf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void put_intrinsics(json& obj, const Camera& c) {
  obj["camera_model"] = c.is_fisheye() ? "OPENCV_FISHEYE" : (c.has_distortion() ? "OPENCV" : "PINHOLE");
  obj["fl_x"] = c.fx;
  obj["fl_y"] = c.fy;
  obj["cx"] = c.cx;
  obj["cy"] = c.cy;
  obj["w"] = c.width;
  obj["h"] = c.height;
  const auto put_nonzero = [&](const char* key, double v) {
    if (v != 0.0) obj[key] = v;
  };
  put_nonzero("k1", c.k1);
  put_nonzero("k2", c.k2);
  put_nonzero("k3", c.k3);
  if (c.is_fisheye()) {
    put_nonzero("k4", c.k4);
  } else {
    put_nonzero("p1", c.p1);
    put_nonzero("p2", c.p2);
  }
}

// The image path as written in file_path: relative to the json's folder when possible.
std::string file_path_of(const View& view, const fs::path& json_dir) {
  if (view.image_path.empty()) return view.name;
  const fs::path image = fs::absolute(view.image_path).lexically_normal();
  const fs::path relative = image.lexically_relative(fs::absolute(json_dir).lexically_normal());
  return (relative.empty() ? image : relative).generic_string();
}

}  // namespace

void write_transforms_json(const fs::path& json_path, const Scene& scene, const TransformsWriteOptions& options) {
  ADF_CHECK(!scene.cameras.empty(), "write_transforms_json: the scene has no camera");
  json root = json::object();
  const bool per_frame = scene.cameras.size() > 1;
  if (!per_frame) put_intrinsics(root, scene.cameras.front());
  if (options.write_aabb_scale) root["aabb_scale"] = scene.aabb_scale;
  json frames = json::array();
  const fs::path json_dir = json_path.has_parent_path() ? json_path.parent_path() : fs::path(".");
  for (const View& view : scene.views) {
    ADF_CHECK(view.camera_index >= 0 && view.camera_index < static_cast<int>(scene.cameras.size()),
              "view camera_index out of range");
    json frame = json::object();
    frame["file_path"] = file_path_of(view, json_dir);
    // cam_from_world (OpenCV axes) -> camera-to-world with OpenGL axes (the flip is its own inverse).
    const Eigen::Matrix4d world_from_gl = view.cam_from_world.inverse().matrix() * opengl_from_opencv();
    json matrix = json::array();
    for (int r = 0; r < 4; ++r) matrix.push_back({world_from_gl(r, 0), world_from_gl(r, 1), world_from_gl(r, 2), world_from_gl(r, 3)});
    frame["transform_matrix"] = std::move(matrix);
    if (per_frame) put_intrinsics(frame, scene.cameras[static_cast<std::size_t>(view.camera_index)]);
    frames.push_back(std::move(frame));
  }
  root["frames"] = std::move(frames);
  write_text_atomically(json_path, root.dump(2) + "\n");
}

}  // namespace adf
