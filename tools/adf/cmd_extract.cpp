// adf extract MODEL: the trained surface as a coloured triangle mesh (MODEL/mesh.ply) in the
// input world frame, the background surface for the hybrid renderer (MODEL/background_mesh.ply),
// and the occupancy grid beside the model (MODEL/occupancy.bin).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "adf/app/extract_job.h"
#include "adf/geometry/model_mesh.h"
#include "command.h"

namespace adf::cli {
namespace {

struct ExtractArgs {
  std::string model;
  std::string out;
  std::string format;  // empty: from --out's extension, else ply
  ModelMeshOptions mesh;
  bool no_color = false;
  bool no_background = false;
  bool keep_hidden = false;
};

void run_extract(ExtractArgs args) {
  std::filesystem::path out = args.out.empty() ? std::filesystem::path(args.model) /
                                                     ("mesh." + (args.format.empty() ? "ply" : args.format))
                                               : std::filesystem::path(args.out);
  if (!args.out.empty() && !args.format.empty()) out.replace_extension("." + args.format);
  args.mesh.colors = !args.no_color;
  args.mesh.background = !args.no_background;
  args.mesh.visible_only = !args.keep_hidden;
  app::run_extract_job(args.model, out, args.mesh);
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<ExtractArgs>();
  CLI::App* cmd = parent.add_subcommand("extract", "Extract the trained surface as a mesh (and save the occupancy grid)");
  cmd->add_option("MODEL", args->model, "Model folder written by adf train")->required();
  cmd->add_option("--resolution", args->mesh.resolution, "Lattice cells across the region of interest")
      ->check(CLI::Range(2, 2048))
      ->capture_default_str();
  cmd->add_option("--format", args->format, "Mesh format (default: ply, or --out's extension)")
      ->check(CLI::IsMember({"ply", "obj"}));
  cmd->add_option("--out", args->out, "Mesh file (default MODEL/mesh.ply)");
  cmd->add_option("--threshold", args->mesh.density_threshold,
                  "Iso level on density sigma, 1 / working-frame units (the scene normalised to the unit ball)")
      ->capture_default_str();
  cmd->add_option("--target-faces", args->mesh.target_faces, "Decimate to about this many faces (0: no decimation)")
      ->capture_default_str();
  cmd->add_flag("--no-color", args->no_color, "Skip vertex colours");
  cmd->add_flag("--keep-hidden", args->keep_hidden,
                "Keep triangles no camera of the capture sees (inside solids, behind walls)");
  cmd->add_flag("--no-background", args->no_background,
                "Skip MODEL/background_mesh.ply (the surface beyond the unit box, which speeds up hybrid rendering)");
  cmd->add_option("--background-resolution", args->mesh.background_resolution,
                  "Lattice cells across the contracted cube [-2,2]^3 for the background mesh (0: as --resolution)")
      ->check(CLI::Range(0, 2048))
      ->capture_default_str();
  cmd->callback([args] { run_extract(*args); });
}

ADF_COMMAND(45, setup);

}  // namespace
}  // namespace adf::cli
