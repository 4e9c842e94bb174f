#pragma once
// `adf eval --pred DIR --gt DIR`: the standard metrics (flow_metrics.h) per file and overall.
//
// Overall figures are pixel-weighted: every valid ground-truth pixel of every file counts once
// (KITTI's and RAFT's convention for Fl-all). mean_file_epe_px is the mean of the per-file EPEs
// instead (Sintel-style per-frame averaging), over the files with at least one valid pixel.
#include <filesystem>
#include <string>
#include <vector>

#include "adf/eval/flow_files.h"
#include "adf/eval/flow_metrics.h"

namespace adf::eval {

struct FlowFileResult {
  std::string name;
  std::filesystem::path pred, gt;
  int width = 0, height = 0;
  FlowErrorCounts counts;
  FlowMetrics metrics;
};

struct FlowEvaluation {
  LabelKind kind = LabelKind::kFlow;  // kDisparity: disparity files (adf eval --disparity)
  std::vector<FlowFileResult> files;  // sorted by name
  FlowMetrics overall;                // pixel-weighted
  double mean_file_epe_px = 0.0;      // mean of per-file EPE (NaN when no file has a valid pixel)
};

// Pairs the folders (flow_files.h) and evaluates each pair; InputError on unpaired files, a size
// mismatch (naming both files) or an unreadable file.
FlowEvaluation evaluate_flow_dirs(const std::filesystem::path& pred_dir, const std::filesystem::path& gt_dir,
                                  LabelKind kind = LabelKind::kFlow);

// A fixed-width text table: one row a file, then the overall rows. Disparities: EPE, D1-all and
// the shares above 1, 2 and 3 px.
std::string format_flow_table(const FlowEvaluation& evaluation);

// JSON text: {"kind": "flow", "overall": {...}, "mean_file_epe_px": x, "files": [{...}]};
// metrics of files without valid pixels are null. Disparities: {"kind": "disparity", ...} with
// valid_pixels, epe_px, d1_all_percent, above_1px_percent, above_2px_percent, above_3px_percent.
std::string flow_evaluation_json(const FlowEvaluation& evaluation);

}  // namespace adf::eval
