// adf audit: the label error of a baked dataset against the scene's exact geometry (docs/audit.md).
#include <cstdio>
#include <memory>
#include <string>

#include "adf/audit/dataset_audit.h"
#include "adf/core/atomic_file.h"
#include "command.h"

namespace adf::cli {
namespace {

struct AuditArgs {
  std::string dataset, truth, json, markdown;
  audit::AuditOptions options;
};

void run_audit(const AuditArgs& args) {
  const std::filesystem::path dataset = args.dataset;
  const std::filesystem::path json_path = args.json.empty() ? dataset / "audit.json" : std::filesystem::path(args.json);
  const std::filesystem::path md_path =
      args.markdown.empty() ? dataset / "audit.md" : std::filesystem::path(args.markdown);
  const audit::DatasetAudit result =
      audit::audit_dataset(dataset, args.truth, args.options, [](int done, int total) {
        std::fprintf(stderr, "\raudit: pair %d/%d", done, total);
        if (done == total) std::fputc('\n', stderr);
      });
  std::fputs(audit::format_audit_table(result).c_str(), stdout);
  write_text_atomically(json_path, audit::audit_json(result));
  write_text_atomically(md_path, audit::audit_markdown(result));
  std::printf("wrote %s and %s\n", json_path.c_str(), md_path.c_str());
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<AuditArgs>();
  CLI::App* cmd = parent.add_subcommand(
      "audit", "Label error of a baked dataset against exact geometry: EPE, outliers, coverage, mask "
               "precision/recall and an ablation over the masks");
  cmd->add_option("DATASET", args->dataset, "Dataset folder written by adf bake")->required();
  cmd->add_option("--truth", args->truth,
                  "Scene with exact geometry: an adf synth folder (mesh.ply) or a .ply/.obj mesh in the dataset's "
                  "world frame")
      ->required();
  cmd->add_option("--json", args->json, "JSON output (default DATASET/audit.json)");
  cmd->add_option("--markdown", args->markdown, "Markdown output (default DATASET/audit.md)");
  cmd->add_option("--visibility-tolerance", args->options.truth.visibility_rel_tolerance,
                  "An occluder must lie this share of the camera-j distance in front of a point");
  cmd->callback([args] { run_audit(*args); });
}

ADF_COMMAND(85, setup);

}  // namespace
}  // namespace adf::cli
