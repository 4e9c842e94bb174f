#pragma once
// The instant-ngp / nerfstudio transforms.json layout.
#include <filesystem>

#include "adf/core/scene.h"

namespace adf {

// Reads cameras, views and aabb_scale (no images). Intrinsics from fl_x/fl_y/cx/cy/w/h or
// camera_angle_x (and _y), per scene or per frame; distortion k1 k2 (k3) p1 p2, or fisheye
// k1..k4 when camera_model is OPENCV_FISHEYE; transform_matrix camera-to-world in the OpenGL
// frame; file_path with or without an extension. Image paths are resolved relative to the
// file's folder. When w/h are absent they are read from the first image of that camera.
//
// Details: a frame's intrinsic keys override the top-level ones key by key, except that a frame
// giving fl_x or camera_angle_x replaces both top-level keys (fl_y / camera_angle_y alike).
// fl_x wins over camera_angle_x (fl_x = 0.5 w / tan(0.5 camera_angle_x)); fl_y comes from fl_y,
// else camera_angle_y, else equals fl_x; cx, cy default to w/2, h/2. Frames with identical
// intrinsics share one Camera. camera_model: PINHOLE, SIMPLE_PINHOLE, OPENCV, OPENCV_FISHEYE;
// when absent, OPENCV if any of k1 k2 k3 p1 p2 is non-zero, else PINHOLE. OPENCV with k3 != 0
// becomes FULL_OPENCV. A file_path that does not exist as given gets .png, .jpg, .jpeg, .exr,
// .tif, .tiff (and upper-case variants) appended in turn. Views keep the order of the frames.
// Missing images follow `missing_images` (scene.h).
Scene read_transforms_json(const std::filesystem::path& json_path,
                           MissingImages missing_images = MissingImages::Error);

struct TransformsWriteOptions {
  // Image paths are written relative to the folder of the json file.
  bool write_aabb_scale = true;
};
// Writes scene.cameras / views (per-frame intrinsics when the scene has more than one camera).
// camera_model is OPENCV_FISHEYE for fisheye cameras, PINHOLE for cameras without distortion,
// else OPENCV (with k3 when non-zero): the projection survives a round trip, the COLMAP model
// name need not (SIMPLE_RADIAL comes back as OPENCV). Frames whose view has no image_path use
// the view's name as file_path.
void write_transforms_json(const std::filesystem::path& json_path, const Scene& scene,
                           const TransformsWriteOptions& options = {});

}  // namespace adf
