#include "adf/app/bake_job.h"

#include <cstdio>
#include <filesystem>
#include <optional>
#include <utility>

#include "adf/app/progress_line.h"
#include "adf/core/folder_lock.h"
#include "adf/field/model.h"
#include "adf/geometry/mesh_io.h"
#include "adf/geometry/model_mesh.h"

namespace adf::app {

bake::BakeSummary run_bake_job(const std::string& model_dir, const std::string& out_dir,
                               const bake::BakeOptions& options) {
  options.check();
  field::Model model = field::load_model(model_dir);
  const FolderLock lock(out_dir, "adf bake");  // one writer a dataset (core/folder_lock.h)
  const std::filesystem::path mesh_path = std::filesystem::path(model_dir) / "mesh.ply";
  std::optional<TriangleMesh> mesh;
  if (options.renderer != bake::RendererChoice::Field && std::filesystem::exists(mesh_path))
    mesh = read_render_mesh(model_dir);
  ProgressLine line(5.0);
  const bake::BakeSummary s = bake::bake_dataset(std::move(model), model_dir, out_dir, options, [&](const bake::BakeProgress& p) {
    const int computed = p.done - p.skipped;
    const double rate = p.elapsed_seconds > 0.0 ? computed / p.elapsed_seconds : 0.0;
    const double eta = rate > 0.0 ? (p.total - p.done) / rate : 0.0;
    char buf[160];
    std::snprintf(buf, sizeof buf, "bake: %d/%d pairs (%d skipped)  %.2f pairs/s  ETA %s", p.done, p.total,
                  p.skipped, rate, format_duration(eta).c_str());
    line.update(buf, p.done == p.total);
  }, mesh ? &*mesh : nullptr);
  line.finish();
  if (!s.textures_note.empty())
    std::printf("foreground textures: renders of the training views (photos not used: %s)\n",
                s.textures_note.c_str());
  std::printf("baked %d %s (%d skipped, already complete) with the %s renderer, mean valid fraction %.3f\n"
              "dataset: %s\n",
              s.baked, options.stereo.enabled ? "stereo pairs" : "pairs", s.skipped, bake::renderer_name(s.renderer),
              s.mean_valid_fraction, out_dir.c_str());
  return s;
}

}  // namespace adf::app
