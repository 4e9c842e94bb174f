// COLMAP sparse models <-> Scene. The file formats are in colmap_text.cpp and colmap_binary.cpp.
#include "adf/core/colmap.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "adf/core/error.h"
#include "colmap_io.h"
#include "missing_images.h"

namespace adf {
namespace detail {
namespace {

// COLMAP's model names by model id (src/colmap/sensor/models.h), to name unsupported ones.
constexpr std::array<const char*, 12> kColmapModelNames = {
    "SIMPLE_PINHOLE", "PINHOLE",        "SIMPLE_RADIAL",      "RADIAL",
    "OPENCV",         "OPENCV_FISHEYE", "FULL_OPENCV",        "FOV",
    "SIMPLE_RADIAL_FISHEYE", "RADIAL_FISHEYE", "THIN_PRISM_FISHEYE", "RAD_TAN_THIN_PRISM_FISHEYE"};

constexpr const char* kSupported =
    "expected one of SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV, OPENCV_FISHEYE";

}  // namespace

CameraModel colmap_model_from_id(int model_id, const std::string& file, int camera_id) {
  if (const auto model = camera_model_from_colmap_id(model_id)) return *model;
  std::string known;
  if (model_id >= 0 && model_id < static_cast<int>(kColmapModelNames.size()))
    known = std::string(" (") + kColmapModelNames[static_cast<std::size_t>(model_id)] + ")";
  throw_input_error(file, "camera " + std::to_string(camera_id),
                    "unsupported camera model id " + std::to_string(model_id) + known + ": " + kSupported);
}

CameraModel colmap_model_from_name(const std::string& name, const std::string& file, int camera_id) {
  if (const auto model = camera_model_from_name(name)) return *model;
  throw_input_error(file, "camera " + std::to_string(camera_id),
                    "unsupported camera model '" + name + "': " + kSupported);
}

}  // namespace detail

namespace {

namespace fs = std::filesystem;

bool has_model_files(const fs::path& dir, const char* ext) {
  return fs::is_regular_file(dir / (std::string("cameras") + ext)) &&
         fs::is_regular_file(dir / (std::string("images") + ext));
}

}  // namespace

bool is_colmap_model_dir(const fs::path& model_dir) {
  return has_model_files(model_dir, ".bin") || has_model_files(model_dir, ".txt");
}

Scene read_colmap_model(const fs::path& model_dir, const fs::path& image_dir, MissingImages missing_images) {
  const bool binary = has_model_files(model_dir, ".bin");
  if (!binary && !has_model_files(model_dir, ".txt"))
    throw_input_error(model_dir.string(), "",
                      "not a COLMAP model: expected cameras.bin and images.bin, or cameras.txt and images.txt");
  const detail::ColmapModel model = binary ? detail::read_colmap_binary(model_dir) : detail::read_colmap_text(model_dir);
  const std::string images_file = (model_dir / (binary ? "images.bin" : "images.txt")).string();
  const std::string cameras_file = (model_dir / (binary ? "cameras.bin" : "cameras.txt")).string();

  Scene scene;
  scene.source = model_dir;
  scene.format = binary ? SceneFormat::ColmapBinary : SceneFormat::ColmapText;
  scene.points = model.points;

  std::vector<detail::ColmapCamera> cameras = model.cameras;
  std::sort(cameras.begin(), cameras.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  std::map<int, int> index_of_id;
  for (const detail::ColmapCamera& c : cameras) {
    if (!index_of_id.emplace(c.id, static_cast<int>(scene.cameras.size())).second)
      throw_input_error(cameras_file, "camera " + std::to_string(c.id), "duplicate camera id");
    scene.cameras.push_back(c.camera);
  }
  if (model.images.empty()) throw_input_error(images_file, "", "no images: expected at least one registered image");

  std::vector<detail::ColmapImage> images = model.images;
  std::sort(images.begin(), images.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<detail::MissingImage> missing;
  for (const detail::ColmapImage& im : images) {
    const std::string field = "image " + std::to_string(im.id) + " (" + im.name + ")";
    const auto cam = index_of_id.find(im.camera_id);
    if (cam == index_of_id.end())
      throw_input_error(images_file, field,
                        "camera_id " + std::to_string(im.camera_id) + " is not in " + cameras_file);
    const double qnorm = im.qvec.norm();
    if (!(qnorm > 1e-12) || !im.tvec.allFinite() || !std::isfinite(qnorm))
      throw_input_error(images_file, field, "expected a finite non-zero quaternion and a finite translation");
    View view;
    view.name = im.name;
    view.camera_index = cam->second;
    view.cam_from_world.rotation =
        Eigen::Quaterniond(im.qvec[0], im.qvec[1], im.qvec[2], im.qvec[3]).normalized().toRotationMatrix();
    view.cam_from_world.translation = im.tvec;
    view.image_path = (image_dir / im.name).lexically_normal();
    if (!fs::is_regular_file(view.image_path))
      missing.push_back({scene.views.size(), images_file, field, im.name, view.image_path});
    scene.views.push_back(std::move(view));
  }
  detail::apply_missing_images_policy(missing, missing_images, scene.views, scene.skipped_images);
  if (!model.point_image_ids.empty()) {
    std::map<int, int> view_of_image_id;  // of the views that were kept
    std::map<std::string, int> view_of_name;
    for (std::size_t v = 0; v < scene.views.size(); ++v) view_of_name.emplace(scene.views[v].name, static_cast<int>(v));
    for (const detail::ColmapImage& im : images)
      if (const auto it = view_of_name.find(im.name); it != view_of_name.end()) view_of_image_id[im.id] = it->second;
    scene.point_views.reserve(model.point_image_ids.size());
    for (const std::vector<int>& ids : model.point_image_ids) {
      std::vector<int> views;
      for (const int id : ids)
        if (const auto it = view_of_image_id.find(id); it != view_of_image_id.end()) views.push_back(it->second);
      std::sort(views.begin(), views.end());
      views.erase(std::unique(views.begin(), views.end()), views.end());  // a view once per point
      scene.point_views.push_back(std::move(views));
    }
  }
  return scene;
}

void write_colmap_model(const fs::path& model_dir, const Scene& scene, bool binary) {
  detail::ColmapModel model;
  for (std::size_t i = 0; i < scene.cameras.size(); ++i)
    model.cameras.push_back({static_cast<int>(i) + 1, scene.cameras[i]});
  for (std::size_t i = 0; i < scene.views.size(); ++i) {
    const View& view = scene.views[i];
    ADF_CHECK(view.camera_index >= 0 && view.camera_index < static_cast<int>(scene.cameras.size()),
              "view camera_index out of range");
    Eigen::Quaterniond q(view.cam_from_world.rotation);
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // COLMAP's canonical sign
    detail::ColmapImage im;
    im.id = static_cast<int>(i) + 1;
    im.qvec = {q.w(), q.x(), q.y(), q.z()};
    im.tvec = view.cam_from_world.translation;
    im.camera_id = view.camera_index + 1;
    im.name = view.name.empty() ? view.image_path.filename().string() : view.name;
    model.images.push_back(std::move(im));
  }
  model.points = scene.points;
  for (const std::vector<int>& views : scene.point_views) {
    std::vector<int> ids;
    for (const int v : views) ids.push_back(v + 1);  // image ids are view index + 1 above
    model.point_image_ids.push_back(std::move(ids));
  }
  fs::create_directories(model_dir);
  if (binary)
    detail::write_colmap_binary(model_dir, model);
  else
    detail::write_colmap_text(model_dir, model);
}

}  // namespace adf
