// adf render MODEL (--cameras CAMS | --held-out) --out DIR: render cameras of a transforms.json-layout
// file, or the model's own held-out views.
#include <cstdio>
#include <memory>

#include "adf/app/progress_line.h"
#include "adf/core/error.h"
#include "adf/core/transforms_json.h"
#include "adf/field/field_renderer.h"
#include "adf/field/render_model.h"
#include "adf/geometry/hybrid_renderer.h"
#include "adf/geometry/mesh_io.h"
#include "adf/geometry/model_mesh.h"
#include "command.h"
#include "render_options.h"

namespace adf::cli {
namespace {

struct RenderArgs {
  std::string model;
  std::string cameras;
  bool held_out = false;
  std::string out;
  bool depth = false;
  int downscale = 1;
  std::string mode = "field";
  int occupancy_refine = 2;
  bool fp32_mlp = false;
};

void run_render(const RenderArgs& args) {
  const field::RenderModel model(field::load_model(args.model),
                                 {.occupancy_refine = args.occupancy_refine, .fp32_mlp = args.fp32_mlp});
  // What to render: (name, camera at full resolution, cam_from_world) per view.
  struct Target {
    std::string name;
    Camera camera;
    Rigid3d cam_from_world;
  };
  std::vector<Target> targets;
  if (args.held_out) {
    const field::Model& m = model.model();
    for (const field::ModelView& v : m.views)
      if (v.holdout) targets.push_back({v.name, m.cameras[static_cast<size_t>(v.camera_index)], v.cam_from_world});
    if (targets.empty())
      throw_input_error(args.model, "views", "expected held-out views (adf train --holdout K or --holdout-pairs K)");
  } else {
    const Scene cams = read_transforms_json(args.cameras, MissingImages::Ignore);
    if (cams.views.empty()) throw_input_error(args.cameras, "frames", "expected at least one camera");
    for (const View& v : cams.views)
      targets.push_back({v.name, cams.cameras[static_cast<size_t>(v.camera_index)], v.cam_from_world});
  }
  std::unique_ptr<HybridRenderer> hybrid;
  if (args.mode == "hybrid") {
    hybrid = std::make_unique<HybridRenderer>(model, read_render_mesh(args.model));
  }
  const std::filesystem::path out(args.out);
  std::filesystem::create_directories(out);
  app::ProgressLine line(5.0);
  for (size_t i = 0; i < targets.size(); ++i) {
    const Target& target = targets[i];
    const Camera camera = target.camera.downscaled(args.downscale);
    const field::RenderedView r = hybrid ? hybrid->render_view(camera, target.cam_from_world)
                                         : field::render_view(model, camera, target.cam_from_world);
    std::string stem = std::filesystem::path(target.name).stem().string();
    if (stem.empty()) stem = "view_" + std::to_string(i);
    write_png(out / (stem + ".png"), r.rgb);
    if (args.depth) write_exr(out / (stem + ".depth.exr"), r.depth_z);
    line.update("rendered " + std::to_string(i + 1) + "/" + std::to_string(targets.size()) + " views", true);
  }
  line.finish();
  std::printf("rendered %zu views to %s\n", targets.size(), out.string().c_str());
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = parent.add_subcommand("render", "Render cameras with a trained model");
  cmd->add_option("MODEL", args->model, "Model folder written by adf train")->required();
  CLI::Option* cameras =
      cmd->add_option("--cameras", args->cameras, "Cameras in the transforms.json layout (same world frame as training)");
  CLI::Option* held_out = cmd->add_flag(
      "--held-out", args->held_out, "Render the model's held-out views (adf train --holdout / --holdout-pairs) instead");
  cameras->excludes(held_out);
  held_out->excludes(cameras);
  cmd->add_option("--out", args->out, "Output folder")->required();
  cmd->add_flag("--depth", args->depth, "Also write midpoint z-depth (float EXR, input units)");
  cmd->add_option("--downscale", args->downscale, "Render at 1/D of the cameras' resolution")->check(CLI::PositiveNumber);
  cmd->add_option("--mode", args->mode, "Renderer: field (occupancy-grid marching) or hybrid (MODEL/mesh.ply + field near it)")
      ->check(CLI::IsMember({"field", "hybrid"}));
  OptionSchema<RenderArgs> render_options;
  add_occupancy_refine_option(render_options, ADF_FIELD(occupancy_refine));
  add_fp32_mlp_option(render_options, ADF_FIELD(fp32_mlp));
  render_options.add_to(*cmd, *args);
  cmd->callback([args, cameras, held_out] {
    if (cameras->count() == 0 && held_out->count() == 0)
      throw CLI::RequiredError("--cameras or --held-out");
    run_render(*args);
  });
}

ADF_COMMAND(50, setup);

}  // namespace
}  // namespace adf::cli
