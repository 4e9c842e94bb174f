// adf synth OUT: render the exact-truth synthetic scene (images, z-depth, mesh, transforms.json).
#include <cstdio>
#include <memory>
#include <string>

#include "adf/synth/synth_options.h"
#include "adf/synth/synth_writer.h"
#include "command.h"

namespace adf::cli {
namespace {

struct SynthArgs {
  std::string out;
  SynthOptions options;
  bool no_shadows = false;
};

void run_synth(const SynthArgs& args) {
  SynthOptions options = args.options;
  options.shadows = !args.no_shadows;
  options.check();
  std::fprintf(stderr, "adf synth: %d views at %dx%d, %d samples per pixel, seed %llu, %s layout, %s texture\n",
               options.views, options.width, options.height, options.samples,
               static_cast<unsigned long long>(options.seed), options.layout.c_str(), options.texture.c_str());
  int last_decile = 0;
  const SynthSummary summary = write_synth_scene(args.out, options, [&](int done, int total) {
    const int decile = done * 10 / total;
    if (decile > last_decile || done == total) {
      last_decile = decile;
      std::fprintf(stderr, "adf synth: rendered %d / %d views\n", done, total);
    }
  });
  std::printf("wrote %s: %d views %dx%d, %d objects, %zu triangles, in %.1f s\n", args.out.c_str(), summary.views,
              summary.width, summary.height, summary.objects, summary.triangles, summary.seconds);
  std::printf("  transforms.json, images/*.png, depth/*.exr (z-depth), mesh.ply, synth.json\n");
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* cmd = parent.add_subcommand(
      "synth", "Render a synthetic textured room with exact depth and poses (a dataset with known truth)");
  cmd->add_option("OUT", args->out, "Output folder (created)")->required();
  cmd->add_option("--views", args->options.views, "Number of views on the camera orbit")->capture_default_str();
  cmd->add_option("--width", args->options.width, "Image width in pixels")->capture_default_str();
  cmd->add_option("--height", args->options.height, "Image height in pixels")->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "Seed of the scene, the cameras and the pixel jitter")->capture_default_str();
  cmd->add_option("--samples", args->options.samples, "Anti-aliasing samples per pixel")->capture_default_str();
  cmd->add_option("--fov", args->options.fov_x_deg, "Horizontal field of view in degrees")->capture_default_str();
  cmd->add_flag("--no-shadows", args->no_shadows, "Light without shadow rays");
  cmd->add_option("--layout", args->options.layout,
                  "room (objects in a room) | unbounded (objects on open ground, surroundings 10-40 m away)")
      ->capture_default_str();
  cmd->add_option("--texture", args->options.texture,
                  "waves (smooth plane waves) | noise (fractal detail down to the pixel, for feature matching)")
      ->capture_default_str();
  cmd->callback([args] { run_synth(*args); });
}

ADF_COMMAND(20, setup);

}  // namespace
}  // namespace adf::cli
