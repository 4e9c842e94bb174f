// adf report: one self-contained HTML page showing a baked dataset (docs/audit.md).
#include <cstdio>
#include <memory>
#include <string>

#include "adf/audit/html_report.h"
#include "command.h"

namespace adf::cli {
namespace {

struct ReportArgs {
  std::string dataset, out;
  audit::ReportOptions options;
};

void setup(CLI::App& parent) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = parent.add_subcommand(
      "report", "Self-contained HTML report of a dataset: frames, flow, masks, validity, histograms and the "
                "audit table when DATASET/audit.json exists");
  cmd->add_option("DATASET", args->dataset, "Dataset folder written by adf bake")->required();
  cmd->add_option("--out", args->out, "HTML file to write")->required();
  cmd->add_option("--thumbnail-width", args->options.thumbnail_width, "Thumbnails are at most this wide (px)");
  cmd->add_option("--bins", args->options.histogram_bins, "Histogram bins");
  cmd->add_option("--validation", args->options.validation,
                  "adf validate's validation.json or its folder (default: DATASET/../validation when present)");
  cmd->callback([args] {
    audit::write_report(args->dataset, args->out, args->options);
    std::printf("wrote %s\n", args->out.c_str());
  });
}

ADF_COMMAND(86, setup);

}  // namespace
}  // namespace adf::cli
