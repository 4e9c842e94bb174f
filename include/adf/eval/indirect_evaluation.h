#pragma once
// `adf eval --pred DIR --frames DIR [--occlusion DIR]`: the indirect metrics (indirect_metrics.h)
// for flows without ground truth, per pair and overall.
//
// Layout (KITTI's image_2/): each flow file pred/<id>_10.{png,flo,pfm} (or pred/<id>.*) is the
// flow from frames/<id>_10.png to frames/<id>_11.png. The optional occlusion mask of a pair is
// occlusion/<stem>.png, else occlusion/<id>.png (stem = the flow file's name without extension),
// any image OpenImageIO reads; a pixel is occluded (excluded) when its brightest channel is
// >= 128 (e.g. a DAVIS foreground mask, white = object). Missing frames or masks are InputErrors
// naming the expected file.
// Overall: pixel-weighted means over every kept pixel, and the means of the per-pair values.
#include <filesystem>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "adf/eval/indirect_metrics.h"

namespace adf::eval {

struct IndirectFileResult {
  std::string name;  // the flow file's stem
  std::filesystem::path pred, frame_i, frame_j;
  std::optional<std::filesystem::path> occlusion;
  int width = 0, height = 0;
  IndirectSums sums;
  IndirectMetrics metrics;
};

struct IndirectEvaluation {
  std::vector<IndirectFileResult> files;  // sorted by name
  IndirectMetrics overall;                // pixel-weighted
  double mean_file_s_loss = 0.0;          // over pairs with kept pixels (NaN when none)
  double mean_file_p_loss_255 = 0.0;
};

// Reads an occlusion mask image (1 = occluded) of the expected size.
std::vector<std::uint8_t> read_occlusion_mask(const std::filesystem::path& path, int width, int height);

IndirectEvaluation evaluate_indirect_dirs(const std::filesystem::path& pred_dir,
                                          const std::filesystem::path& frames_dir,
                                          const std::optional<std::filesystem::path>& occlusion_dir = std::nullopt);

std::string format_indirect_table(const IndirectEvaluation& evaluation);

// JSON text: {"kind": "indirect", "overall": {...}, "mean_file_s_loss", "mean_file_p_loss_255",
// "files": [{...}]}.
std::string indirect_evaluation_json(const IndirectEvaluation& evaluation);

}  // namespace adf::eval
