#pragma once
// COLMAP sparse models (cameras, images, points3D) in text and binary.
#include <filesystem>

#include "adf/core/scene.h"

namespace adf {

// Reads cameras.{txt,bin}, images.{txt,bin} and, when present, points3D.{txt,bin} from
// `model_dir` (no image pixels). Image paths resolve against `image_dir`.
// Supports SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV (k4..k6 = 0),
// OPENCV_FISHEYE; any other model is an InputError naming the file and camera id.
// .bin files are read when cameras.bin and images.bin exist, else the .txt files. Cameras keep
// the order of their ids (the file's ids are not kept); views are sorted by image name. Missing
// images follow `missing_images` (scene.h). A truncated binary file is an InputError naming the
// file and the record being read.
Scene read_colmap_model(const std::filesystem::path& model_dir, const std::filesystem::path& image_dir,
                        MissingImages missing_images = MissingImages::Error);

// True when model_dir holds cameras and images files (.bin or .txt).
bool is_colmap_model_dir(const std::filesystem::path& model_dir);

// Writes the model (points3D included, with no tracks) in text or binary form. Cameras get ids
// 1..n in the order of scene.cameras, images ids 1..n in the order of scene.views; image names
// are the views' names. Points are written with colour 0 0 0 and error -1 (unknown).
void write_colmap_model(const std::filesystem::path& model_dir, const Scene& scene, bool binary);

}  // namespace adf
