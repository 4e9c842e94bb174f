// adf render MODEL --cameras CAMS --out DIR: render cameras of a transforms.json-layout file.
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
  const Scene cams = read_transforms_json(args.cameras, MissingImages::Ignore);
  if (cams.views.empty()) throw_input_error(args.cameras, "frames", "expected at least one camera");
  std::unique_ptr<HybridRenderer> hybrid;
  if (args.mode == "hybrid") {
    hybrid = std::make_unique<HybridRenderer>(model, read_render_mesh(args.model));
  }
  const std::filesystem::path out(args.out);
  std::filesystem::create_directories(out);
  app::ProgressLine line(5.0);
  for (size_t i = 0; i < cams.views.size(); ++i) {
    const View& view = cams.views[i];
    const Camera camera = cams.cameras[static_cast<size_t>(view.camera_index)].downscaled(args.downscale);
    const field::RenderedView r = hybrid ? hybrid->render_view(camera, view.cam_from_world)
                                         : field::render_view(model, camera, view.cam_from_world);
    std::string stem = std::filesystem::path(view.name).stem().string();
    if (stem.empty()) stem = "view_" + std::to_string(i);
    write_png(out / (stem + ".png"), r.rgb);
    if (args.depth) write_exr(out / (stem + ".depth.exr"), r.depth_z);
    line.update("rendered " + std::to_string(i + 1) + "/" + std::to_string(cams.views.size()) + " views", true);
  }
  line.finish();
  std::printf("rendered %zu views to %s\n", cams.views.size(), out.string().c_str());
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = parent.add_subcommand("render", "Render cameras with a trained model");
  cmd->add_option("MODEL", args->model, "Model folder written by adf train")->required();
  cmd->add_option("--cameras", args->cameras, "Cameras in the transforms.json layout (same world frame as training)")
      ->required();
  cmd->add_option("--out", args->out, "Output folder")->required();
  cmd->add_flag("--depth", args->depth, "Also write midpoint z-depth (float EXR, input units)");
  cmd->add_option("--downscale", args->downscale, "Render at 1/D of the cameras' resolution")->check(CLI::PositiveNumber);
  cmd->add_option("--mode", args->mode, "Renderer: field (occupancy-grid marching) or hybrid (MODEL/mesh.ply + field near it)")
      ->check(CLI::IsMember({"field", "hybrid"}));
  OptionSchema<RenderArgs> render_options;
  add_occupancy_refine_option(render_options, ADF_FIELD(occupancy_refine));
  add_fp32_mlp_option(render_options, ADF_FIELD(fp32_mlp));
  render_options.add_to(*cmd, *args);
  cmd->callback([args] { run_render(*args); });
}

ADF_COMMAND(50, setup);

}  // namespace
}  // namespace adf::cli
