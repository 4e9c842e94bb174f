#include "bake_job.h"

#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

#include "adf/core/folder_lock.h"
#include "adf/field/model.h"
#include "adf/geometry/mesh_io.h"
#include "adf/geometry/model_mesh.h"
#include "command.h"
#include "progress.h"

namespace adf::cli {

void add_renderer_option(CLI::App& cmd, bake::RendererChoice& renderer) {
  const std::map<std::string, bake::RendererChoice> renderers = {{"auto", bake::RendererChoice::Auto},
                                                                  {"field", bake::RendererChoice::Field},
                                                                  {"hybrid", bake::RendererChoice::Hybrid}};
  cmd.add_option("--renderer", renderer,
                 "field | hybrid (mesh-guided, needs MODEL/mesh.ply) | auto (hybrid when the mesh exists; default)")
      ->transform(CLI::CheckedTransformer(renderers, CLI::ignore_case));
}

void add_mask_threshold_options(CLI::App& cmd, bake::MaskThresholds& thresholds) {
  for (const bake::MaskSpec& spec : bake::kMasks)  // CLI11 shows each default (=0.3)
    cmd.add_option(std::string(spec.flag), thresholds[spec.mask], std::string(spec.help));
}

void add_bake_options(CLI::App& cmd, bake::BakeOptions& o, std::string& pairs_file) {
  cmd.add_option("--pairs", o.pairs, "Number of sampled pose pairs (default 20)");
  cmd.add_option("--seed", o.seed, "Random seed (pairs, foreground)");
  cmd.add_option("--foreground", o.bake.num_foreground, "Moving foreground pieces per pair (0: none)");
  cmd.add_option("--width", o.width, "Output width (default: training resolution)");
  cmd.add_option("--height", o.height, "Output height (default: training resolution)");
  cmd.add_option("--pairs-file", pairs_file, "JSON pairs: [{\"i\":3,\"j\":7}] or {cam_from_world_i, cam_from_world_j}");
  add_renderer_option(cmd, o.renderer);
  add_occupancy_refine_option(cmd, o.occupancy_refine);
  add_fp32_mlp_option(cmd, o.fp32_mlp);
  cmd.add_option("--textures", o.textures,
                 "Foreground textures: photos (the training photos) | renders (of the training views) | auto "
                 "(photos when found; default)")
      ->transform(CLI::CheckedTransformer(bake::texture_choices(), CLI::ignore_case));
  cmd.add_option("--pairs-in-flight", o.pairs_in_flight,
                 "Pairs baked at once (default 3; the dataset does not depend on it, memory grows with it)");
  add_mask_threshold_options(cmd, o.bake.thresholds);
}

void run_bake_job(const std::string& model_dir, const std::string& out_dir, const bake::BakeOptions& options) {
  options.check();
  const field::Model model = field::load_model(model_dir);
  const FolderLock lock(out_dir, "adf bake");  // one writer a dataset (core/folder_lock.h)
  const std::filesystem::path mesh_path = std::filesystem::path(model_dir) / "mesh.ply";
  std::optional<TriangleMesh> mesh;
  if (options.renderer != bake::RendererChoice::Field && std::filesystem::exists(mesh_path))
    mesh = read_render_mesh(model_dir);
  ProgressLine line(5.0);
  const bake::BakeSummary s = bake::bake_dataset(model, model_dir, out_dir, options, [&](const bake::BakeProgress& p) {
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
  std::printf("baked %d pairs (%d skipped, already complete) with the %s renderer, mean valid fraction %.3f\n"
              "dataset: %s\n",
              s.baked, s.skipped, bake::renderer_name(s.renderer), s.mean_valid_fraction, out_dir.c_str());
}

}  // namespace adf::cli
