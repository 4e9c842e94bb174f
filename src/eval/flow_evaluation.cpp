#include "adf/eval/flow_evaluation.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "adf/core/error.h"
#include "adf/eval/flow_files.h"

namespace adf::eval {
namespace {

std::string fmt(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

std::string table_row(const std::string& name, const std::string& pixels, const FlowMetrics& m, LabelKind kind) {
  char buf[256];
  if (kind == LabelKind::kDisparity)  // the shares above 1, 2 and 3 px
    std::snprintf(buf, sizeof buf, "%-24s %10s %9s %8s %8s %8s %8s\n", name.c_str(), pixels.c_str(),
                  fmt(m.epe_px, 4).c_str(), fmt(m.fl_all_percent, 2).c_str(), fmt(100.0 - m.acc_1px_percent, 2).c_str(),
                  fmt(100.0 - m.acc_2px_percent, 2).c_str(), fmt(100.0 - m.acc_3px_percent, 2).c_str());
  else
    std::snprintf(buf, sizeof buf, "%-24s %10s %9s %8s %8s %8s %8s\n", name.c_str(), pixels.c_str(),
                  fmt(m.epe_px, 4).c_str(), fmt(m.fl_all_percent, 2).c_str(), fmt(m.acc_1px_percent, 2).c_str(),
                  fmt(m.acc_3px_percent, 2).c_str(), fmt(m.acc_5px_percent, 2).c_str());
  return buf;
}

nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json metrics_json(const FlowMetrics& m, LabelKind kind) {
  if (kind == LabelKind::kDisparity)
    return {{"valid_pixels", m.valid_pixels},
            {"epe_px", number_or_null(m.epe_px)},
            {"d1_all_percent", number_or_null(m.fl_all_percent)},
            {"above_1px_percent", number_or_null(100.0 - m.acc_1px_percent)},
            {"above_2px_percent", number_or_null(100.0 - m.acc_2px_percent)},
            {"above_3px_percent", number_or_null(100.0 - m.acc_3px_percent)}};
  return {{"valid_pixels", m.valid_pixels},
          {"epe_px", number_or_null(m.epe_px)},
          {"fl_all_percent", number_or_null(m.fl_all_percent)},
          {"acc_1px_percent", number_or_null(m.acc_1px_percent)},
          {"acc_3px_percent", number_or_null(m.acc_3px_percent)},
          {"acc_5px_percent", number_or_null(m.acc_5px_percent)}};
}

}  // namespace

FlowEvaluation evaluate_flow_dirs(const std::filesystem::path& pred_dir, const std::filesystem::path& gt_dir,
                                  LabelKind kind) {
  FlowEvaluation evaluation;
  evaluation.kind = kind;
  FlowErrorCounts total;
  double epe_sum = 0.0;
  std::size_t files_with_pixels = 0;
  for (const FlowFilePair& pair : pair_flow_files(pred_dir, gt_dir, kind)) {
    const bake::FlowField pred = read_flow_file(pair.pred, kind);
    const bake::FlowField gt = read_flow_file(pair.gt, kind);
    FlowFileResult r;
    r.name = pair.name;
    r.pred = pair.pred;
    r.gt = pair.gt;
    r.width = gt.width;
    r.height = gt.height;
    r.counts = count_flow_errors(pred, gt, pair.pred.string(), pair.gt.string());
    r.metrics = metrics_from_counts(r.counts);
    total.add(r.counts);
    if (r.counts.valid_pixels > 0) {
      epe_sum += r.metrics.epe_px;
      ++files_with_pixels;
    }
    evaluation.files.push_back(std::move(r));
  }
  evaluation.overall = metrics_from_counts(total);
  evaluation.mean_file_epe_px = files_with_pixels ? epe_sum / static_cast<double>(files_with_pixels)
                                                  : std::numeric_limits<double>::quiet_NaN();
  return evaluation;
}

std::string format_flow_table(const FlowEvaluation& evaluation) {
  const LabelKind kind = evaluation.kind;
  const bool disparity = kind == LabelKind::kDisparity;
  char header[256];
  std::snprintf(header, sizeof header, "%-24s %10s %9s %8s %8s %8s %8s\n", "file", "valid px", "EPE px",
                disparity ? "D1-all%" : "Fl-all%", disparity ? ">1px%" : "<1px%", disparity ? ">2px%" : "<3px%",
                disparity ? ">3px%" : "<5px%");
  std::string out = header;
  for (const FlowFileResult& r : evaluation.files)
    out += table_row(r.name, std::to_string(r.metrics.valid_pixels), r.metrics, kind);
  out += std::string(81, '-') + "\n";
  out += table_row("all (pixel-weighted)", std::to_string(evaluation.overall.valid_pixels), evaluation.overall, kind);
  out += "mean of per-file EPE     " + fmt(evaluation.mean_file_epe_px, 4) + " px over " +
         std::to_string(evaluation.files.size()) + " files\n";
  return out;
}

std::string flow_evaluation_json(const FlowEvaluation& evaluation) {
  nlohmann::json j;
  j["kind"] = evaluation.kind == LabelKind::kDisparity ? "disparity" : "flow";
  j["overall"] = metrics_json(evaluation.overall, evaluation.kind);
  j["mean_file_epe_px"] = number_or_null(evaluation.mean_file_epe_px);
  j["files"] = nlohmann::json::array();
  for (const FlowFileResult& r : evaluation.files) {
    nlohmann::json f = metrics_json(r.metrics, evaluation.kind);
    f["name"] = r.name;
    f["pred"] = r.pred.string();
    f["gt"] = r.gt.string();
    f["width"] = r.width;
    f["height"] = r.height;
    j["files"].push_back(std::move(f));
  }
  return j.dump(2) + "\n";
}

}  // namespace adf::eval
