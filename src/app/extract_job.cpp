#include "adf/app/extract_job.h"

#include <cstdio>
#include <string>

#include "adf/app/progress_line.h"
#include "adf/field/model.h"
#include "adf/geometry/mesh_io.h"

namespace adf::app {

void run_extract_job(const std::filesystem::path& model_dir, const std::filesystem::path& out_arg,
                     ModelMeshOptions mesh_options) {
  const std::filesystem::path out = out_arg.empty() ? model_dir / "mesh.ply" : out_arg;
  mesh_options.source = model_dir.string();
  mesh_options.check();
  const field::Model model = field::load_model(model_dir);
  ProgressLine line(5.0);
  const TriangleMesh mesh = extract_model_mesh(model, mesh_options, [&](std::string_view stage, double fraction) {
    line.update("extract: " + std::string(stage) + " " + std::to_string(static_cast<int>(100.0 * fraction)) + "%");
  });
  line.finish();
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  write_mesh(out, mesh);
  // Before the occupancy grid: adf run takes occupancy.bin as the stage's completion mark.
  const std::filesystem::path background_path = background_mesh_path(model_dir);
  std::filesystem::remove(background_path);  // a stale one would not match this mesh
  if (mesh_options.background) {
    const TriangleMesh background = extract_background_mesh(model, mesh_options, [&](std::string_view stage, double f) {
      line.update("extract: " + std::string(stage) + " " + std::to_string(static_cast<int>(100.0 * f)) + "%");
    });
    line.finish();
    if (!background.empty()) {
      write_mesh(background_path, background);
      std::printf("wrote the background mesh (%zu triangles beyond the unit box) to %s\n",
                  background.num_triangles(), background_path.string().c_str());
    } else {
      std::printf("no surface beyond the unit box: no background mesh\n");
    }
  }

  const std::filesystem::path grid_path = occupancy_grid_path(model_dir);
  save_occupancy_grid(grid_path, model.occupancy);
  std::printf("wrote %zu vertices, %zu triangles to %s; occupancy grid to %s\n", mesh.num_vertices(),
              mesh.num_triangles(), out.string().c_str(), grid_path.string().c_str());
}

}  // namespace adf::app
