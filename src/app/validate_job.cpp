#include "adf/app/validate_job.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>

#include "adf/app/progress_line.h"
#include "adf/field/model.h"
#include "adf/geometry/model_mesh.h"
#include "adf/validate/validation_io.h"

namespace adf::app {

namespace {

std::string cell(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string row(const std::string& label, const validate::ValidationMetrics& m) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-24s %8s %8s %8s %7s %7s %7s %8s %8s %7s %7s\n", label.c_str(),
                cell(m.warp_error, 2).c_str(), cell(m.warp_error_classical, 2).c_str(),
                cell(m.warp_error_zero_flow, 2).c_str(), cell(m.warp_error_ratio, 3).c_str(),
                cell(m.ssim_error, 4).c_str(), cell(m.ssim_error_classical, 4).c_str(),
                cell(m.label_vs_classical_median_px, 3).c_str(), cell(m.motion_median_px, 1).c_str(),
                cell(m.psnr, 2).c_str(), cell(100.0 * m.valid_fraction, 1).c_str());
  return buf;
}

}  // namespace

std::string format_validation_table(const validate::ValidationReport& r) {
  std::string out;
  char head[512];
  std::snprintf(head, sizeof head, "%-24s %8s %8s %8s %7s %7s %7s %8s %8s %7s %7s\n", "pair (i, j)", "warp",
                "classic", "zero", "ratio", "S_loss", "S_cls", "|l-c|px", "motionpx", "PSNR", "valid%");
  out += head;
  for (const validate::PairValidation& p : r.pairs) out += row(p.name_i + ", " + p.name_j, p.metrics);
  out += row("overall (pixel-weighted)", r.overall);
  return out;
}

validate::ValidationReport run_validate_job(const std::filesystem::path& model_dir,
                                            const std::filesystem::path& out_dir,
                                            const validate::ValidationOptions& options) {
  options.check();
  field::Model model = field::load_model(model_dir);
  std::optional<TriangleMesh> mesh;
  if (options.renderer != bake::RendererChoice::Field && std::filesystem::exists(model_dir / "mesh.ply"))
    mesh = read_render_mesh(model_dir);
  ProgressLine line(5.0);
  const validate::ValidationReport report =
      validate::validate_model(std::move(model), model_dir, mesh ? &*mesh : nullptr, options, [&](const validate::ValidationProgress& p) {
        line.update("validate: " + std::to_string(p.done) + "/" + std::to_string(p.total) + " held-out pairs, " +
                        format_duration(p.elapsed_seconds),
                    p.done == p.total);
      });
  line.finish();
  validate::write_validation(out_dir, report);
  std::printf("%s", format_validation_table(report).c_str());
  std::printf("warp error (0..255) of the labels vs the classical flow (DIS) and zero flow on the same pixels; "
              "%s renderer; validation: %s\n",
              report.renderer.c_str(), validate::validation_json_path(out_dir).c_str());
  return report;
}

}  // namespace adf::app
