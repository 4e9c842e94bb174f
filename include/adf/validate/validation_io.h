#pragma once
// DIR/validation.json and the images beside it (docs/validate.md):
//   DIR/<pair id>/real_i.png        photo i undistorted to the bake camera
//   DIR/<pair id>/render_i.png      the rendered frame i
//   DIR/<pair id>/real_j_warped.png photo j warped to frame i by the labels
//   DIR/<pair id>/error.png         |photo i - warped photo j| x 4 on the evaluated pixels
//   DIR/<pair id>/valid.png         the labels' validity (white: valid)
// validation.json is written last (atomically, as every file), so it exists only complete.
// Keys scripts rely on: "overall" and "pairs" (a list), each with warp_error,
// warp_error_zero_flow, warp_error_classical, ssim_error, ssim_error_classical,
// label_vs_classical_median_px, psnr, valid_fraction; "thresholds"; "model".
#include <filesystem>
#include <string>

#include "adf/validate/validation.h"

namespace adf::validate {

inline constexpr const char* kValidationFormatName = "adf-validation";
inline constexpr int kValidationFormatVersion = 1;

// "validation.json" in dir.
std::filesystem::path validation_json_path(const std::filesystem::path& dir);

// The JSON text of a report (NaN figures as null).
std::string validation_json_text(const ValidationReport& report);

// Writes the images of every pair, then validation.json.
void write_validation(const std::filesystem::path& dir, const ValidationReport& report);

// Reads validation.json back (everything but the images and the per-pixel sums). InputError
// naming the file and field on anything malformed.
ValidationReport read_validation(const std::filesystem::path& json_file);

// The image files of pair `id`, relative to the validation folder, in the order of the header.
struct PairImageFiles {
  std::string real_i, render_i, real_j_warped, error, valid;
};
PairImageFiles pair_image_files(int pair_index);

}  // namespace adf::validate
