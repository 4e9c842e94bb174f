#pragma once
// A scene: posed photos of one static capture, as read from transforms.json or a COLMAP model.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "adf/core/camera.h"
#include "adf/core/image.h"
#include "adf/core/pose.h"

namespace adf {

struct View {
  std::string name;                   // image name as the input spells it (file_path / COLMAP name)
  std::filesystem::path image_path;   // resolved path on disk
  int camera_index = 0;               // into Scene::cameras
  Rigid3d cam_from_world;             // OpenCV camera frame, input world frame and units
};

enum class SceneFormat { TransformsJson, ColmapText, ColmapBinary };
std::string_view scene_format_name(SceneFormat format);  // "transforms.json", "COLMAP text", ...

// A view whose image file does not exist. Error (the default): load fails with an InputError
// naming the first missing image and how many are missing. Skip: such views are dropped and
// their names listed in Scene::skipped_images (loading fails only when no view is left). A
// silent skip would hide a broken capture, so dropping is an explicit choice of the caller
// (the CLI's --skip-missing-images). Ignore: views are kept whether or not their image exists,
// for files that only describe cameras (adf render --cameras).
enum class MissingImages { Error, Skip, Ignore };

struct Scene {
  std::filesystem::path source;  // the file or folder that was loaded
  SceneFormat format = SceneFormat::TransformsJson;
  std::vector<Camera> cameras;   // intrinsics at the loaded (possibly downscaled) resolution
  std::vector<View> views;
  std::vector<Image8> images;    // one per view when images were loaded, else empty
  // One per view when images were loaded: the image's alpha (w * h) when it has one (the RGB in
  // `images` is then composited over SceneLoadOptions::background), empty for opaque images.
  std::vector<std::vector<std::uint8_t>> alpha;
  Eigen::Vector3f background = Eigen::Vector3f::Ones();  // what RGBA images were composited over
  std::vector<Eigen::Vector3d> points;  // sparse points in the world frame (COLMAP), may be empty
  // Per point, the indices into `views` of the views that observe it (COLMAP's tracks, views
  // dropped for a missing image left out): empty, or one per point.
  std::vector<std::vector<int>> point_views;
  std::vector<std::string> skipped_images;  // names of views dropped by MissingImages::Skip
  double aabb_scale = 1.0;       // instant-ngp's aabb_scale (1 when the input has none)
  int downscale = 1;             // factor applied to the input images and intrinsics

  // Normalisation into the field's working frame: x_work = work_from_world * x_world.
  // The region of interest lies in the unit ball of the working frame; see normalization.h.
  Sim3d work_from_world;

  const Camera& camera_of(int view_index) const { return cameras[views[view_index].camera_index]; }
};

struct SceneLoadOptions {
  // Decode every image (in parallel) and check its size against its camera's w/h. When false
  // no pixel is read (except an image header where transforms.json gives no w/h).
  bool load_images = true;
  // Integer factor applied to the images and the intrinsics (>= 1); 0: the smallest factor that
  // leaves at most max_view_pixels pixels in every view (smallest_downscale of each camera),
  // decided from the cameras before any pixel is read. Scene::downscale says which was applied.
  int downscale = 1;
  long max_view_pixels = 0;  // with downscale 0 (> 0)
  Eigen::Vector3f background = Eigen::Vector3f::Ones();  // RGBA composited over this colour
  MissingImages missing_images = MissingImages::Error;

  void check() const;  // InputError for a bad downscale / max_view_pixels or a background outside [0, 1]
};

// The smallest integer factor that brings a width x height image to at most max_pixels pixels
// (1 for images already that small; the downscaled size as Camera::downscaled rounds it).
int smallest_downscale(int width, int height, long max_pixels);

// SCENE may be: a folder holding transforms.json; the path of a transforms*.json file; a COLMAP
// model folder (sparse/0/, or the folder holding cameras.{txt,bin} and images.{txt,bin}), with
// the photos in images/ beside or above it (the model folder, its parent, grandparent or
// great-grandparent: capture/sparse/0 -> capture/images); or a capture folder holding sparse/0/
// or a model in sparse/. COLMAP .bin files are preferred over .txt when both exist.
// The result's cameras are downscaled by options.downscale and work_from_world is set
// (normalization.h). Throws InputError (one line: file, field, what was expected) on any bad
// input, including an image whose size disagrees with its camera's w/h.
Scene load_scene(const std::filesystem::path& path, const SceneLoadOptions& options = {});

}  // namespace adf
