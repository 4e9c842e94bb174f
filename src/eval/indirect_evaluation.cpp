#include "adf/eval/indirect_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <system_error>

#include "adf/core/error.h"
#include "adf/eval/flow_files.h"

namespace adf::eval {
namespace {

std::string frame_id(const std::string& stem) {
  const std::string suffix = "_10";
  if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0)
    return stem.substr(0, stem.size() - suffix.size());
  return stem;
}

std::filesystem::path require_file(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw_input_error(path.string(), "file", "missing: expected " + what);
  return path;
}

std::string fmt(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

std::string table_row(const std::string& name, const std::string& pixels, double s_loss, double p_loss) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-24s %10s %9s %9s\n", name.c_str(), pixels.c_str(), fmt(s_loss, 4).c_str(),
                fmt(p_loss, 3).c_str());
  return buf;
}

nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json metrics_json(const IndirectMetrics& m) {
  return {{"pixels", m.pixels}, {"s_loss", number_or_null(m.s_loss)}, {"p_loss_255", number_or_null(m.p_loss_255)}};
}

}  // namespace

std::vector<std::uint8_t> read_occlusion_mask(const std::filesystem::path& path, int width, int height) {
  const Image8 image = read_image_rgb8(path);
  if (image.width != width || image.height != height)
    throw_input_error(path.string(), "size",
                      "expected " + std::to_string(width) + "x" + std::to_string(height) + " as the frames, got " +
                          std::to_string(image.width) + "x" + std::to_string(image.height));
  std::vector<std::uint8_t> occluded(static_cast<std::size_t>(width) * height);
  for (std::size_t p = 0; p < occluded.size(); ++p) {
    const std::uint8_t* rgb = image.rgb.data() + p * 3;
    occluded[p] = std::max({rgb[0], rgb[1], rgb[2]}) >= 128 ? 1 : 0;
  }
  return occluded;
}

IndirectEvaluation evaluate_indirect_dirs(const std::filesystem::path& pred_dir,
                                          const std::filesystem::path& frames_dir,
                                          const std::optional<std::filesystem::path>& occlusion_dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(frames_dir, ec))
    throw_input_error(frames_dir.string(), "folder", "expected a folder of frames <id>_10.png, <id>_11.png");
  if (occlusion_dir && !std::filesystem::is_directory(*occlusion_dir, ec))
    throw_input_error(occlusion_dir->string(), "folder", "expected a folder of occlusion masks");
  IndirectEvaluation evaluation;
  IndirectSums total;
  double s_sum = 0.0, p_sum = 0.0;
  std::size_t files_with_pixels = 0;
  for (const auto& [stem, pred_path] : list_flow_files(pred_dir)) {
    IndirectFileResult r;
    r.name = stem;
    r.pred = pred_path;
    const std::string id = frame_id(stem);
    r.frame_i = require_file(frames_dir / (id + "_10.png"), "frame i of flow " + pred_path.filename().string());
    r.frame_j = require_file(frames_dir / (id + "_11.png"), "frame j of flow " + pred_path.filename().string());
    const bake::FlowField flow = read_flow_file(pred_path);
    const Image8 frame_i = read_image_rgb8(r.frame_i);
    const Image8 frame_j = read_image_rgb8(r.frame_j);
    if (frame_j.width != frame_i.width || frame_j.height != frame_i.height)
      throw_input_error(r.frame_j.string(), "size",
                        "expected " + std::to_string(frame_i.width) + "x" + std::to_string(frame_i.height) +
                            " as " + r.frame_i.string());
    if (flow.width != frame_i.width || flow.height != frame_i.height)
      throw_input_error(pred_path.string(), "size",
                        "expected " + std::to_string(frame_i.width) + "x" + std::to_string(frame_i.height) +
                            " as " + r.frame_i.string() + ", got " + std::to_string(flow.width) + "x" +
                            std::to_string(flow.height));
    std::vector<std::uint8_t> occluded;
    if (occlusion_dir) {
      std::filesystem::path mask = *occlusion_dir / (stem + ".png");
      if (!std::filesystem::is_regular_file(mask, ec)) mask = *occlusion_dir / (id + ".png");
      r.occlusion = require_file(mask, "the occlusion mask of flow " + pred_path.filename().string() + " (" +
                                           stem + ".png or " + id + ".png)");
      occluded = read_occlusion_mask(mask, frame_i.width, frame_i.height);
    }
    r.width = frame_i.width;
    r.height = frame_i.height;
    r.sums = indirect_sums(frame_i, frame_j, flow, occluded);
    r.metrics = indirect_metrics_from_sums(r.sums);
    total.add(r.sums);
    if (r.sums.pixels > 0) {
      s_sum += r.metrics.s_loss;
      p_sum += r.metrics.p_loss_255;
      ++files_with_pixels;
    }
    evaluation.files.push_back(std::move(r));
  }
  evaluation.overall = indirect_metrics_from_sums(total);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double count = static_cast<double>(files_with_pixels);
  evaluation.mean_file_s_loss = files_with_pixels ? s_sum / count : nan;
  evaluation.mean_file_p_loss_255 = files_with_pixels ? p_sum / count : nan;
  return evaluation;
}

std::string format_indirect_table(const IndirectEvaluation& evaluation) {
  char header[256];
  std::snprintf(header, sizeof header, "%-24s %10s %9s %9s\n", "pair", "kept px", "S_loss", "P_loss");
  std::string out = header;
  for (const IndirectFileResult& r : evaluation.files)
    out += table_row(r.name, std::to_string(r.metrics.pixels), r.metrics.s_loss, r.metrics.p_loss_255);
  out += std::string(55, '-') + "\n";
  out += table_row("all (pixel-weighted)", std::to_string(evaluation.overall.pixels), evaluation.overall.s_loss,
                   evaluation.overall.p_loss_255);
  out += table_row("mean of per-pair values", "", evaluation.mean_file_s_loss, evaluation.mean_file_p_loss_255);
  out += "S_loss = mean(1 - SSIM), P_loss = mean |I_i - I_i'| in 0..255, over non-occluded in-frame pixels\n";
  return out;
}

std::string indirect_evaluation_json(const IndirectEvaluation& evaluation) {
  nlohmann::json j;
  j["kind"] = "indirect";
  j["overall"] = metrics_json(evaluation.overall);
  j["mean_file_s_loss"] = number_or_null(evaluation.mean_file_s_loss);
  j["mean_file_p_loss_255"] = number_or_null(evaluation.mean_file_p_loss_255);
  j["files"] = nlohmann::json::array();
  for (const IndirectFileResult& r : evaluation.files) {
    nlohmann::json f = metrics_json(r.metrics);
    f["name"] = r.name;
    f["pred"] = r.pred.string();
    f["frame_i"] = r.frame_i.string();
    f["frame_j"] = r.frame_j.string();
    f["occlusion"] = r.occlusion ? nlohmann::json(r.occlusion->string()) : nlohmann::json(nullptr);
    f["width"] = r.width;
    f["height"] = r.height;
    j["files"].push_back(std::move(f));
  }
  return j.dump(2) + "\n";
}

}  // namespace adf::eval
