// adf pose PHOTOS --out SCENE: register a folder of photos with COLMAP into a scene that
// `adf train` reads (SCENE/sparse/0, SCENE/images).
#include <cstdio>
#include <map>
#include <memory>

#include "command.h"
#include "pose_job.h"

namespace adf::cli {
namespace {

void setup(CLI::App& parent) {
  auto job = std::make_shared<PoseJob>();
  CLI::App* cmd = parent.add_subcommand("pose", "Register a folder of photos with COLMAP (CPU) into a scene");
  cmd->add_option("PHOTOS", job->photos, "Folder of photos (.jpg, .png, .tif, .bmp)")->required();
  cmd->add_option("--out", job->out, "Scene folder to write (sparse/0, images/, colmap.log, pose.json)")->required();
  const std::map<std::string, Matcher> matchers = {
      {"auto", Matcher::Auto}, {"sequential", Matcher::Sequential}, {"exhaustive", Matcher::Exhaustive}};
  cmd->add_option("--matcher", job->matcher,
                  "auto (sequential for many photos named as video frames, else exhaustive), sequential, exhaustive")
      ->transform(CLI::CheckedTransformer(matchers, CLI::ignore_case));
  cmd->add_option("--camera-model", job->camera_model,
                  "COLMAP camera model shared by all photos: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, "
                  "FULL_OPENCV, OPENCV_FISHEYE");
  cmd->add_option("--threads", job->threads, "COLMAP threads (0: all cores)");
  cmd->add_option("--max-image-size", job->max_image_size,
                  "Extract features on photos resized to this longest side in pixels (0: COLMAP's default, 3200)");
  cmd->add_option("--min-inliers", job->min_inliers,
                  "Fewest 2D-3D inliers to register a photo, twice that for the first pair (0: COLMAP's 30 and 100; "
                  "~15 for small, weakly textured photos)");
  cmd->add_option("--min-registered", job->min_registered,
                  "Fewest photos that must register, as a fraction; fewer is an error, more but not all a warning");
  cmd->callback([job] {
    const PoseSummary s = run_pose_job(*job);
    std::printf("posed %d of %d photos (%s matching) in %.1f s: %s\n", s.registered, s.photos, matcher_name(s.matcher),
                s.seconds, job->out.c_str());
  });
}

ADF_COMMAND(25, setup);

}  // namespace
}  // namespace adf::cli
