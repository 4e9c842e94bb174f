// adf extract MODEL: the trained surface as a coloured triangle mesh (MODEL/mesh.ply) in the
// input world frame, and the occupancy grid beside the model (MODEL/occupancy.bin).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "adf/core/error.h"
#include "adf/geometry/mesh_io.h"
#include "adf/geometry/model_mesh.h"
#include "command.h"
#include "progress.h"

namespace adf::cli {
namespace {

struct ExtractArgs {
  std::string model;
  std::string out;
  std::string format;  // empty: from --out's extension, else ply
  ModelMeshOptions mesh;
  bool no_color = false;
};

void run_extract(ExtractArgs args) {
  const std::filesystem::path model_dir(args.model);
  std::filesystem::path out = args.out.empty() ? model_dir / ("mesh." + (args.format.empty() ? "ply" : args.format))
                                               : std::filesystem::path(args.out);
  if (!args.out.empty() && !args.format.empty()) out.replace_extension("." + args.format);
  args.mesh.source = args.model;
  args.mesh.colors = !args.no_color;
  args.mesh.check();
  const field::Model model = field::load_model(model_dir);
  ProgressLine line(5.0);
  const TriangleMesh mesh = extract_model_mesh(model, args.mesh, [&](std::string_view stage, double fraction) {
    line.update("extract: " + std::string(stage) + " " + std::to_string(static_cast<int>(100.0 * fraction)) + "%");
  });
  line.finish();
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  write_mesh(out, mesh);
  const std::filesystem::path grid_path = occupancy_grid_path(model_dir);
  save_occupancy_grid(grid_path, model.occupancy);
  std::printf("wrote %zu vertices, %zu triangles to %s; occupancy grid to %s\n", mesh.num_vertices(),
              mesh.num_triangles(), out.string().c_str(), grid_path.string().c_str());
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
  cmd->callback([args] { run_extract(*args); });
}

ADF_COMMAND(45, setup);

}  // namespace
}  // namespace adf::cli
