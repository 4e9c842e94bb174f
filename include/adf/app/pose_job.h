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

inline constexpr int kFirstOctaveAuto = -2;
inline constexpr int kFirstOctaveAutoMinSide = 800;
inline constexpr int kVocabTreeWords = 1024;
inline constexpr int kVocabTreeTrainingPhotos = 60;
inline constexpr int kVocabTreeIterations = 5;  // of its k-means (COLMAP: 11)

struct PoseJob {
  std::filesystem::path photos;  // folder of photos (not searched recursively)
  std::filesystem::path out;     // scene folder to write
  Matcher matcher = Matcher::Auto;
  std::string camera_model = "OPENCV";  // one COLMAP model that the scene loader reads (colmap.h)
  int threads = 0;                      // 0: all cores
  // SIFT on photos resized to this longest side (0: COLMAP's 3200). 800: on the fox's 1920x1080
  // photos the camera centres agree with the given poses as closely as at 1200, 1600 or with
  // COLMAP's defaults (0.05% of the extent), 4x faster than at 1600; training runs at 480x270.
  int max_image_size = 800;
  double min_registered = 0.5;          // fraction of the photos; fewer registered is an error
  // Fewest 2D-3D inliers to register a photo (COLMAP's Mapper.abs_pose_min_num_inliers, the
  // initial pair needing twice as many); 0: COLMAP's defaults (30, initial pair 100). Small or
  // weakly textured photos with a few hundred features each register better with ~15.
  int min_inliers = 0;
  // The speed levers, COLMAP's option and its default in brackets. adf's defaults are measured
  // (docs/benchmarks.md, "Pose"): on a 250-photo 800x533 synth capture they pose every photo in
  // 139 s against 337 s with COLMAP's, camera centres 0.045-0.078% of the extent from the
  // truth (COLMAP's: 0.039%); the fox's 50 photos 50 of 50 in 26-43 s (COLMAP's: 163 s).
  // SiftExtraction.first_octave [-1: every photo upsampled 2x first]. kFirstOctaveAuto: 0 for
  // photos of at least kFirstOctaveAutoMinSide pixels on their longest side (after
  // max_image_size), else -1: at 200x150 the native-size pyramid leaves too few features to
  // register reliably, at 800x533 it registers every photo.
  int first_octave = kFirstOctaveAuto;
  int max_features = 8192;        // SiftExtraction.max_num_features [8192]
  // SequentialMatching.overlap [10]. With quadratic_overlap, photo i is matched with i+1..i+6 and
  // i+8, i+16, i+32: the fox's photos (a walk around it, not a video) need the far pairs (without
  // them 31 of 50 register, at overlap 5 or 10).
  int overlap = 6;
  bool quadratic_overlap = true;  // SequentialMatching.quadratic_overlap [1]
  // The vocabulary-tree matcher: each photo matched with the vocab_tree_images photos whose
  // features look most like its own (VocabTreeMatching.num_images [100]). The tree is built from
  // the capture's own features (no tree file is shipped): kVocabTreeWords words from at most
  // kVocabTreeTrainingPhotos photos in kVocabTreeIterations k-means rounds, ~40 s.
  int vocab_tree_images = 20;
  double ba_global_ratio = 1.4;   // Mapper.ba_global_images_ratio and _points_ratio [1.1]
  int ba_global_iterations = 20;  // Mapper.ba_global_max_num_iterations [50]

  void check() const;  // InputError naming the bad option
  // first_octave, with kFirstOctaveAuto resolved for photos whose longest side is `photo_side`.
  int first_octave_for(int photo_side) const;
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
