// Reading the instant-ngp / nerfstudio transforms.json layout (the writer is in
// transforms_json_write.cpp).
#include "adf/core/transforms_json.h"

#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "adf/core/error.h"
#include "json_util.h"
#include "missing_images.h"

namespace adf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::array<const char*, 14> kNumericIntrinsicKeys = {
    "fl_x", "fl_y", "camera_angle_x", "camera_angle_y", "cx", "cy", "w",
    "h",    "k1",   "k2",             "k3",             "k4", "p1", "p2"};

constexpr std::array<const char*, 10> kImageExtensions = {".png", ".jpg", ".jpeg", ".exr", ".tif",
                                                           ".tiff", ".PNG", ".JPG", ".JPEG", ".EXR"};

// The intrinsic keys of one frame, merged from the top level and the frame: frames with equal
// specs share one Camera. `origin` says which field each value came from (for messages).
struct IntrinsicsSpec {
  std::string camera_model;  // empty when absent
  std::map<std::string, double> values;
  std::map<std::string, std::string> origin;

  bool operator<(const IntrinsicsSpec& b) const {
    return std::tie(camera_model, values) < std::tie(b.camera_model, b.values);
  }
  std::optional<double> get(const std::string& key) const {
    const auto it = values.find(key);
    return it == values.end() ? std::nullopt : std::optional<double>(it->second);
  }
  std::string field(const std::string& key) const {
    const auto it = origin.find(key);
    return it == origin.end() ? key : it->second;
  }
};

// Reads the intrinsic keys present in `obj`; `prefix` is "" (top level) or "frames[i].".
IntrinsicsSpec read_spec(const json& obj, const std::string& file, const std::string& prefix) {
  IntrinsicsSpec spec;
  for (const char* key : kNumericIntrinsicKeys) {
    const std::string field = prefix + key;
    if (const auto v = detail::json_number(obj, key, file, field)) {
      spec.values[key] = *v;
      spec.origin[key] = field;
    }
  }
  if (const auto it = obj.find("camera_model"); it != obj.end() && !it->is_null()) {
    if (!it->is_string())
      throw_input_error(file, prefix + "camera_model",
                        std::string("expected a string, got ") + it->type_name() + " " + it->dump());
    spec.camera_model = it->get<std::string>();
    spec.origin["camera_model"] = prefix + "camera_model";
  }
  return spec;
}

// Frame keys override top-level keys; a frame focal length (fl_* or camera_angle_*) replaces
// both top-level forms of that axis.
IntrinsicsSpec merge_specs(const IntrinsicsSpec& top, const IntrinsicsSpec& frame) {
  IntrinsicsSpec merged = top;
  for (const auto& [fl, angle] : {std::pair{"fl_x", "camera_angle_x"}, std::pair{"fl_y", "camera_angle_y"}}) {
    if (frame.values.count(fl) || frame.values.count(angle)) {
      merged.values.erase(fl), merged.values.erase(angle);
      merged.origin.erase(fl), merged.origin.erase(angle);
    }
  }
  for (const auto& [key, value] : frame.values) {
    merged.values[key] = value;
    merged.origin[key] = frame.origin.at(key);
  }
  if (!frame.camera_model.empty()) {
    merged.camera_model = frame.camera_model;
    merged.origin["camera_model"] = frame.origin.at("camera_model");
  }
  return merged;
}

int image_dimension(const IntrinsicsSpec& spec, const std::string& key, const std::string& file) {
  const double v = *spec.get(key);
  if (!(v >= 1.0) || v != std::floor(v) || v > 1e6)
    throw_input_error(file, spec.field(key), "expected a positive whole number of pixels, got " + json(v).dump());
  return static_cast<int>(v);
}

double focal_from_angle(const IntrinsicsSpec& spec, const std::string& key, int size_px,
                        const std::string& file) {
  const double angle = *spec.get(key);
  if (!(angle > 0.0 && angle < std::numbers::pi))
    throw_input_error(file, spec.field(key), "expected a field of view in (0, pi) radians, got " + json(angle).dump());
  return 0.5 * size_px / std::tan(0.5 * angle);
}

CameraModel resolve_model(const IntrinsicsSpec& spec, const Camera& c, const std::string& file) {
  const bool radial_tangential = c.k1 != 0.0 || c.k2 != 0.0 || c.k3 != 0.0 || c.p1 != 0.0 || c.p2 != 0.0;
  const std::string& name = spec.camera_model;
  const auto reject = [&](const char* key, const std::string& why) {
    if (spec.get(key).value_or(0.0) != 0.0)
      throw_input_error(file, spec.field(key), "expected 0 or absent: " + why);
  };
  if (name == "OPENCV_FISHEYE") {
    reject("p1", "OPENCV_FISHEYE has no tangential terms");
    reject("p2", "OPENCV_FISHEYE has no tangential terms");
    return CameraModel::OpenCVFisheye;
  }
  reject("k4", "k4 is used only by camera_model OPENCV_FISHEYE");
  if (name == "PINHOLE" || name == "SIMPLE_PINHOLE") {
    for (const char* key : {"k1", "k2", "k3", "p1", "p2"}) reject(key, "camera_model " + name + " has no distortion");
    return CameraModel::Pinhole;
  }
  if (name == "OPENCV" || (name.empty() && radial_tangential))
    return c.k3 != 0.0 ? CameraModel::FullOpenCV : CameraModel::OpenCV;
  if (name.empty()) return CameraModel::Pinhole;
  throw_input_error(file, spec.field("camera_model"),
                    "unknown camera model '" + name + "': expected PINHOLE, SIMPLE_PINHOLE, OPENCV or OPENCV_FISHEYE");
}

// `first_image` supplies w/h when the spec lacks them.
Camera resolve_camera(IntrinsicsSpec spec, const fs::path& first_image, const std::string& file,
                      const std::string& frame_field) {
  if (!spec.get("w") || !spec.get("h")) {
    const Eigen::Vector2i size = read_image_size(first_image);
    for (const auto& [key, v] : {std::pair{"w", size.x()}, std::pair{"h", size.y()}}) {
      if (!spec.get(key)) {
        spec.values[key] = v;
        spec.origin[key] = key + std::string(" (from ") + first_image.string() + ")";
      }
    }
  }
  Camera c;
  c.width = image_dimension(spec, "w", file);
  c.height = image_dimension(spec, "h", file);
  if (const auto fl_x = spec.get("fl_x"))
    c.fx = *fl_x;
  else if (spec.get("camera_angle_x"))
    c.fx = focal_from_angle(spec, "camera_angle_x", c.width, file);
  else
    throw_input_error(file, frame_field,
                      "missing intrinsics: expected fl_x or camera_angle_x, in the frame or at the top level");
  if (const auto fl_y = spec.get("fl_y"))
    c.fy = *fl_y;
  else if (spec.get("camera_angle_y"))
    c.fy = focal_from_angle(spec, "camera_angle_y", c.height, file);
  else
    c.fy = c.fx;
  for (const auto& [key, f] : {std::pair{"fl_x", c.fx}, std::pair{"fl_y", c.fy}}) {
    if (!(f > 0.0)) throw_input_error(file, spec.field(key), "expected a positive focal length in pixels");
  }
  c.cx = spec.get("cx").value_or(0.5 * c.width);
  c.cy = spec.get("cy").value_or(0.5 * c.height);
  c.k1 = spec.get("k1").value_or(0.0);
  c.k2 = spec.get("k2").value_or(0.0);
  c.k3 = spec.get("k3").value_or(0.0);
  c.k4 = spec.get("k4").value_or(0.0);
  c.p1 = spec.get("p1").value_or(0.0);
  c.p2 = spec.get("p2").value_or(0.0);
  c.model = resolve_model(spec, c, file);
  return c;
}

bool same_camera(const Camera& a, const Camera& b) {
  return a.model == b.model && a.width == b.width && a.height == b.height && a.fx == b.fx &&
         a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.k1 == b.k1 && a.k2 == b.k2 &&
         a.k3 == b.k3 && a.k4 == b.k4 && a.p1 == b.p1 && a.p2 == b.p2;
}

// The nearest rotation to `m` (SVD), after checking that `m` is one up to rounding: 1e-3 admits
// matrices printed with 4+ significant digits but rejects scaled or sheared ones.
Eigen::Matrix3d checked_rotation(const Eigen::Matrix3d& m, const std::string& file, const std::string& field) {
  const double error = (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(error <= 1e-3) || m.determinant() <= 0.0)
    throw_input_error(file, field,
                      "expected a rigid camera-to-world transform: the upper-left 3x3 is not a rotation "
                      "(|R^T R - I| = " + json(error).dump() + ", det = " + json(m.determinant()).dump() + ")");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

// transform_matrix (camera-to-world, OpenGL camera axes) -> cam_from_world (OpenCV axes).
Rigid3d read_pose(const json& frame, const std::string& file, const std::string& field) {
  const auto it = frame.find("transform_matrix");
  if (it == frame.end()) throw_input_error(file, field, "missing; expected a 4x4 camera-to-world matrix");
  const json& m = *it;
  if (!m.is_array()) throw_input_error(file, field, std::string("expected a 4x4 array, got ") + m.type_name());
  if (m.size() != 4) throw_input_error(file, field, "expected 4x4, got " + std::to_string(m.size()) + " rows");
  Eigen::Matrix4d world_from_gl;
  for (int r = 0; r < 4; ++r) {
    const json& row = m[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4)
      throw_input_error(file, field + "[" + std::to_string(r) + "]",
                        "expected 4x4, row " + std::to_string(r) + " has " +
                            (row.is_array() ? std::to_string(row.size()) + " entries" : std::string("no array")));
    for (int col = 0; col < 4; ++col) {
      const json& v = row[static_cast<std::size_t>(col)];
      if (!v.is_number())
        throw_input_error(file, field + "[" + std::to_string(r) + "][" + std::to_string(col) + "]",
                          std::string("expected a number, got ") + v.type_name() + " " + v.dump());
      world_from_gl(r, col) = v.get<double>();
    }
  }
  if ((world_from_gl.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6)
    throw_input_error(file, field + "[3]", "expected the last row to be [0, 0, 0, 1]");
  const Eigen::Matrix4d world_from_cv = world_from_gl * opengl_from_opencv();
  Rigid3d world_from_cam;
  world_from_cam.rotation = checked_rotation(world_from_cv.topLeftCorner<3, 3>(), file, field);
  world_from_cam.translation = world_from_cv.topRightCorner<3, 1>();
  return world_from_cam.inverse();
}

// The image of `file_path` (relative to `dir`): as given, else with an image extension appended.
std::optional<fs::path> find_image(const fs::path& dir, const std::string& file_path) {
  const fs::path given = (dir / file_path).lexically_normal();
  if (fs::is_regular_file(given)) return given;
  for (const char* ext : kImageExtensions) {
    const fs::path candidate = given.string() + ext;
    if (fs::is_regular_file(candidate)) return candidate;
  }
  return std::nullopt;
}

}  // namespace

Scene read_transforms_json(const fs::path& json_path, MissingImages missing_images) {
  const std::string file = json_path.string();
  const json root = detail::parse_json_file(json_path);
  if (!root.is_object()) throw_input_error(file, "", std::string("expected a JSON object, got ") + root.type_name());
  const auto frames_it = root.find("frames");
  if (frames_it == root.end() || !frames_it->is_array())
    throw_input_error(file, "frames", "expected an array of frames");
  const json& frames = *frames_it;
  if (frames.empty()) throw_input_error(file, "frames", "no frames: expected at least one");

  Scene scene;
  scene.source = json_path;
  scene.format = SceneFormat::TransformsJson;
  if (const auto aabb = detail::json_number(root, "aabb_scale", file, "aabb_scale")) {
    if (!(*aabb > 0.0)) throw_input_error(file, "aabb_scale", "expected a positive number, got " + json(*aabb).dump());
    scene.aabb_scale = *aabb;
  }

  const fs::path dir = json_path.parent_path();
  const IntrinsicsSpec top = read_spec(root, file, "");
  std::vector<IntrinsicsSpec> specs;
  std::vector<detail::MissingImage> missing;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string prefix = "frames[" + std::to_string(i) + "]";
    const json& frame = frames[i];
    if (!frame.is_object()) throw_input_error(file, prefix, std::string("expected an object, got ") + frame.type_name());
    const auto fp = frame.find("file_path");
    if (fp == frame.end() || !fp->is_string())
      throw_input_error(file, prefix + ".file_path", "expected a string (the image path)");
    View view;
    view.name = fp->get<std::string>();
    view.cam_from_world = read_pose(frame, file, prefix + ".transform_matrix");
    if (const auto image = find_image(dir, view.name)) {
      view.image_path = *image;
    } else {
      view.image_path = (dir / view.name).lexically_normal();
      missing.push_back({scene.views.size(), file, prefix + ".file_path", view.name, view.image_path});
    }
    view.camera_index = static_cast<int>(i);  // the frame index until cameras are assigned
    specs.push_back(merge_specs(top, read_spec(frame, file, prefix + ".")));
    scene.views.push_back(std::move(view));
  }
  detail::apply_missing_images_policy(missing, missing_images, scene.views, scene.skipped_images);

  std::map<IntrinsicsSpec, int> camera_of_spec;
  for (View& view : scene.views) {
    const std::size_t frame = static_cast<std::size_t>(view.camera_index);
    auto [it, inserted] = camera_of_spec.try_emplace(specs[frame], 0);
    if (inserted) {
      const Camera camera =
          resolve_camera(specs[frame], view.image_path, file, "frames[" + std::to_string(frame) + "]");
      int index = -1;
      for (std::size_t c = 0; c < scene.cameras.size(); ++c)
        if (same_camera(scene.cameras[c], camera)) index = static_cast<int>(c);
      if (index < 0) {
        index = static_cast<int>(scene.cameras.size());
        scene.cameras.push_back(camera);
      }
      it->second = index;
    }
    view.camera_index = it->second;
  }
  return scene;
}

}  // namespace adf
