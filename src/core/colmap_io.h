#pragma once
// Private: COLMAP sparse model records as the files hold them, and their text and binary
// readers and writers (colmap_text.cpp, colmap_binary.cpp). colmap.cpp maps them to a Scene.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "adf/core/camera.h"

namespace adf::detail {

struct ColmapCamera {
  int id = 0;
  Camera camera;
};

struct ColmapImage {
  int id = 0;
  Eigen::Vector4d qvec = {1.0, 0.0, 0.0, 0.0};  // cam_from_world rotation (w, x, y, z)
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();  // cam_from_world translation
  int camera_id = 0;
  std::string name;
};

struct ColmapModel {
  std::vector<ColmapCamera> cameras;
  std::vector<ColmapImage> images;
  std::vector<Eigen::Vector3d> points;  // points3D xyz (colours and errors are not kept)
  // Per point, the ids of the images that observe it, as its track lists them (an image once
  // per 2D observation). Empty, or one per point.
  std::vector<std::vector<int>> point_image_ids;
};

// Readers: the points3D file is optional. Throw InputError naming the file and the record.
ColmapModel read_colmap_text(const std::filesystem::path& model_dir);
ColmapModel read_colmap_binary(const std::filesystem::path& model_dir);
// Writers: every file written atomically; points with colour 0, error -1 and their tracks'
// image ids (point2D index -1: the images hold no 2D observations).
void write_colmap_text(const std::filesystem::path& model_dir, const ColmapModel& model);
void write_colmap_binary(const std::filesystem::path& model_dir, const ColmapModel& model);

// The camera model of a COLMAP model id or name, or an InputError naming `file` and the camera
// (COLMAP models adf does not support are named in the message).
CameraModel colmap_model_from_id(int model_id, const std::string& file, int camera_id);
CameraModel colmap_model_from_name(const std::string& name, const std::string& file, int camera_id);

}  // namespace adf::detail
