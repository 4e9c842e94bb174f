// adf eval: a flow method's accuracy, against ground truth (--gt: EPE, Fl-all, 1/3/5 px accuracy)
// or, without it, by the paper's indirect SSIM and photometric losses (--frames, Eq. 16-17).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "adf/core/atomic_file.h"
#include "adf/eval/flow_evaluation.h"
#include "adf/eval/indirect_evaluation.h"
#include "command.h"

namespace adf::cli {
namespace {

struct EvalArgs {
  std::string pred, gt, frames, occlusion, json;
  bool disparity = false;
};

void run_eval(const EvalArgs& args) {
  std::string table, json;
  if (!args.gt.empty()) {
    const eval::FlowEvaluation evaluation = eval::evaluate_flow_dirs(
        args.pred, args.gt, args.disparity ? eval::LabelKind::kDisparity : eval::LabelKind::kFlow);
    table = eval::format_flow_table(evaluation);
    if (!args.json.empty()) json = eval::flow_evaluation_json(evaluation);
  } else {
    std::optional<std::filesystem::path> occlusion;
    if (!args.occlusion.empty()) occlusion = args.occlusion;
    const eval::IndirectEvaluation evaluation = eval::evaluate_indirect_dirs(args.pred, args.frames, occlusion);
    table = eval::format_indirect_table(evaluation);
    if (!args.json.empty()) json = eval::indirect_evaluation_json(evaluation);
  }
  std::fputs(table.c_str(), stdout);
  if (!args.json.empty()) {
    write_text_atomically(args.json, json);
    std::printf("wrote %s\n", args.json.c_str());
  }
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = parent.add_subcommand(
      "eval", "Evaluate predicted flows: EPE, Fl-all, 1/3/5 px accuracy against ground truth (--gt), "
              "or the paper's SSIM and photometric losses without it (--frames)");
  cmd->add_option("--pred", args->pred, "Folder of predicted flows (.png KITTI, .flo, .pfm)")->required();
  CLI::Option* gt = cmd->add_option(
      "--gt", args->gt, "Folder of ground-truth flows, paired with --pred by file name without extension");
  CLI::Option* frames = cmd->add_option(
      "--frames", args->frames, "Folder of frames <id>_10.png, <id>_11.png (KITTI image_2/) for the indirect metrics");
  CLI::Option* occlusion = cmd->add_option(
      "--occlusion", args->occlusion, "With --frames: folder of occlusion masks <name>.png (>= 128 = occluded, excluded)");
  CLI::Option* disparity = cmd->add_flag(
      "--disparity", args->disparity,
      "With --gt: the files are disparities (KITTI disparity .png, 1-channel .pfm): EPE, D1-all, > 1/2/3 px");
  cmd->add_option("--json", args->json, "Also write the results to this JSON file");
  disparity->needs(gt);
  gt->excludes(frames);
  occlusion->needs(frames);
  cmd->callback([args, gt, frames] {
    if (gt->count() == 0 && frames->count() == 0) throw CLI::RequiredError("--gt or --frames");
    run_eval(*args);
  });
}

ADF_COMMAND(80, setup);

}  // namespace
}  // namespace adf::cli
