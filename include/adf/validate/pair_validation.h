#pragma once
// Scoring one pair's labels against the real photos (`adf validate`).
//
// Inputs, all at frame i's (pinhole) size unless said: the real photos of frames i and j
// undistorted to their pinhole cameras (undistort.h), the labels (flow i -> j with the bake's
// final validity), a classical flow from the two photos (classical_flow.h) and the rendered
// frame i.
//
// Evaluated pixels E: the label is valid, the classical flow's target lies inside frame j, and
// the photos cover the pixel in frame i and the targets of the label, the classical flow and zero
// flow in frame j (`inside` of undistort.h). On E, with I_i' = photo j warped to frame i by a
// flow (bake/warp.h: bilinear backward warp):
//  - warp error: mean |I_i - I_i'| in 0..255 units, averaged over RGB (the paper's P_loss);
//  - SSIM error: mean of 1 - SSIM(I_i, I_i') (bake/ssim.h's map; the paper's S_loss). Pixels
//    where a warp has no sample take I_i's value so that they do not disturb their neighbours'
//    windows (as eval/indirect_metrics.h);
// each for the labels, zero flow and the classical flow. Also:
//  - |label - classical| in px on the pixels of E where the classical flow is consistent;
//  - the labels' magnitude |label| on E (how far the pair moves);
//  - PSNR of the rendered frame i against photo i, over the pixels the photo covers.
// The sums are kept so that pairs pool pixel-weighted (ValidationSums::add).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "adf/bake/flow_field.h"
#include "adf/core/image.h"
#include "adf/validate/classical_flow.h"

namespace adf::validate {

// What pools over pairs: sums over evaluated pixels, the samples medians need, the PSNR's SSE.
struct ValidationSums {
  std::size_t pixels = 0;      // in frame i
  std::size_t valid = 0;       // labels valid
  std::size_t evaluated = 0;   // |E|
  double warp = 0.0, warp_zero = 0.0, warp_classical = 0.0;  // sums of |I_i - I_i'| (0..255, mean over RGB)
  double ssim = 0.0, ssim_zero = 0.0, ssim_classical = 0.0;  // sums of 1 - SSIM
  std::vector<float> label_vs_classical_px;  // on consistent pixels of E
  std::vector<float> motion_px;              // |label| on E
  double render_sse = 0.0;                   // sum of squared differences (RGB in [0, 1])
  std::size_t render_samples = 0;            // channel values in render_sse
  void add(const ValidationSums& other);
};

// The figures of validation.json (NaN where there is no pixel to average).
struct ValidationMetrics {
  double warp_error = 0.0, warp_error_zero_flow = 0.0, warp_error_classical = 0.0;
  double ssim_error = 0.0, ssim_error_zero_flow = 0.0, ssim_error_classical = 0.0;
  double warp_error_ratio = 0.0;  // warp_error / warp_error_classical
  double label_vs_classical_median_px = 0.0;
  double consistent_fraction = 0.0;  // consistent pixels of E / |E|
  double motion_median_px = 0.0, motion_p10_px = 0.0, motion_p90_px = 0.0;
  double psnr = 0.0;
  double valid_fraction = 0.0;       // labels valid / pixels
  double evaluated_fraction = 0.0;   // |E| / pixels
  std::size_t pixels = 0, valid = 0, evaluated = 0;
};

ValidationMetrics metrics_from_sums(const ValidationSums& sums);

// The images of a pair (8-bit, frame i's size).
struct PairImages {
  Image8 real_i;         // photo i undistorted
  Image8 render_i;       // the rendered frame i (set by validate_pair)
  Image8 real_j_warped;  // photo j warped to frame i by the labels (black where the warp has no sample)
  Image8 error;          // |I_i - I_i'| x 4 in grey on E, dark red elsewhere
  Image8 valid;          // white: labels valid, black: rejected
};

struct PairInputs {
  const ImageF* real_i = nullptr;                  // RGB in [0, 1]
  std::span<const std::uint8_t> inside_i;          // photo i covers the pixel
  const ImageF* real_j = nullptr;                  // frame j's size
  std::span<const std::uint8_t> inside_j;
  const Image8* render_i = nullptr;
  const bake::FlowField* labels = nullptr;         // with its validity mask
  const ClassicalFlow* classical = nullptr;        // frame i's size (forward), frame j's (backward)
};

struct PairScore {
  ValidationSums sums;
  PairImages images;
};

// InputError when sizes disagree.
PairScore score_pair(const PairInputs& in);

}  // namespace adf::validate
