#pragma once
// Registering a photo folder with COLMAP (CPU SIFT features, matching, incremental mapping)
// into a scene that `adf train` reads: OUT/sparse/0 (the model with the most registered
// photos) and OUT/images (the photos, linked). The job of `adf pose`, and the first stage of
// `adf run` / `adf batch` for a capture without poses.
#include <filesystem>
#include <string>
#include <vector>

#include "adf/app/pose_photos.h"

namespace adf::app {

struct PoseJob {
  std::filesystem::path photos;  // folder of photos (not searched recursively)
  std::filesystem::path out;     // scene folder to write
  Matcher matcher = Matcher::Auto;
  std::string camera_model = "OPENCV";  // one COLMAP model that the scene loader reads (colmap.h)
  int threads = 0;                      // 0: all cores
  int max_image_size = 0;               // SIFT on photos resized to this longest side (0: COLMAP's 3200)
  double min_registered = 0.5;          // fraction of the photos; fewer registered is an error
  // Fewest 2D-3D inliers to register a photo (COLMAP's Mapper.abs_pose_min_num_inliers, the
  // initial pair needing twice as many); 0: COLMAP's defaults (30, initial pair 100). Small or
  // weakly textured photos with a few hundred features each register better with ~15.
  int min_inliers = 0;
  // The speed levers (COLMAP's option and default in brackets; docs/benchmarks.md "Pose" has the
  // measurements behind adf's defaults):
  int first_octave = -1;          // SiftExtraction.first_octave [-1: every photo upsampled 2x first]
  int max_features = 8192;        // SiftExtraction.max_num_features [8192]
  int overlap = 10;               // SequentialMatching.overlap [10]
  bool quadratic_overlap = true;  // SequentialMatching.quadratic_overlap [1]
  double ba_global_ratio = 1.1;   // Mapper.ba_global_images_ratio and _points_ratio [1.1]
  int ba_global_iterations = 50;  // Mapper.ba_global_max_num_iterations [50]

  void check() const;  // InputError naming the bad option
};

struct PoseSummary {
  int photos = 0;
  int registered = 0;
  std::vector<std::string> unregistered;  // photo names COLMAP did not register
  Matcher matcher = Matcher::Exhaustive;
  double seconds = 0.0;
};

// The scene folder holds a complete pose result (OUT/sparse/0 is moved in as the last step).
bool pose_complete(const std::filesystem::path& out);

// Runs COLMAP; its own output goes to OUT/colmap.log, progress (step, elapsed time) to stderr.
// InputError when colmap is not on PATH, the folder holds no photo, OUT already holds a model,
// no model is registered or fewer than min_registered of the photos; std::runtime_error when a
// COLMAP step fails. A partial registration above the minimum is a warning on stderr. OUT/pose.json
// records the summary.
PoseSummary run_pose_job(const PoseJob& job);

}  // namespace adf::app
