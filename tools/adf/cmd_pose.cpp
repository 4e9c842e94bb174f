// adf pose PHOTOS --out SCENE: register a folder of photos with COLMAP into a scene that
// `adf train` reads (SCENE/sparse/0, SCENE/images).
#include <cstdio>
#include <memory>

#include "adf/app/pose_job.h"
#include "command.h"
#include "job_options.h"

namespace adf::cli {
namespace {

void setup(CLI::App& parent) {
  auto job = std::make_shared<app::PoseJob>();
  CLI::App* cmd = parent.add_subcommand("pose", "Register a folder of photos with COLMAP (CPU) into a scene");
  cmd->add_option("PHOTOS", job->photos, "Folder of photos (.jpg, .png, .tif, .bmp)")->required();
  cmd->add_option("--out", job->out, "Scene folder to write (sparse/0, images/, colmap.log, pose.json)")->required();
  pose_option_schema().add_to(*cmd, *job);
  cmd->add_option("--threads", job->threads, "COLMAP threads (0: all cores)");
  cmd->callback([job] {
    const app::PoseSummary s = app::run_pose_job(*job);
    std::printf("posed %d of %d photos (%s matching) in %.1f s: %s\n", s.registered, s.photos, matcher_name(s.matcher),
                s.seconds, job->out.c_str());
  });
}

ADF_COMMAND(25, setup);

}  // namespace
}  // namespace adf::cli
