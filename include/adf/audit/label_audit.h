#pragma once
// Label error of one pair against the truth (docs/audit.md), as pure sums over pixels.
//
// Pixels of frame i fall in two groups: foreground (mask channel foreground > 0; the pieces'
// flow is an exact homography by construction) and background (everything else). Foreground
// pixels are only counted (ForegroundCounts) and kept out of every other figure.
// For a background pixel:
//  - labelled: the .flo has a value there; in frame: the label's target lies in frame j;
//  - truly visible in both: a true surface, visible in frame j (TrueLabels::visible_in_j) and
//    its true target not covered by a foreground piece in frame j (the pieces' cover in frame j
//    is their frame-i pixels forward-mapped by their own exact flow, each to the 2 x 2 pixels
//    around its target);
//  - bad: no true surface, not truly visible in both, or end-point error > 3 px;
//  - a mask rejects it when its stored value >= the manifest's threshold or is NaN
//    (bake::combine_masks, the bake's own rule); valid under a mask set = labelled, in frame
//    and no mask of the set rejects it.
// Mask detection (precision / recall at catching bad labels) is over the candidates: background
// labelled pixels whose label lands in frame j.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "adf/audit/audit_dataset.h"
#include "adf/audit/true_labels.h"
#include "adf/bake/masks.h"

namespace adf::audit {

inline constexpr double kBadLabelErrorPx = 3.0;

// A mask set: an OR of bake::mask_bit(m), the bake's own rejection bits, so that a pixel's
// combine_masks reasons masked with bake::kAllMaskBits are the set of masks rejecting it (the
// out-of-frame bit is not a mask).
struct AblationRow {
  std::string name;    // "no masks", "M_occ only", ..., "all masks", "all but M_occ", ...
  std::uint8_t masks;  // the mask set applied
};
inline constexpr int kNumAblationRows = 2 + 2 * bake::kNumMasks;
// no masks, each alone (in bake::kMasks order), all masks, all but one (the same order).
const std::array<AblationRow, kNumAblationRows>& ablation_rows();

// Detectors scored for precision / recall: each mask alone, then all combined.
inline constexpr int kNumDetectors = bake::kNumMasks + 1;
struct Detector {
  std::string name;  // the mask's label, with its channel when that differs ("M_occ (AO)"); "all combined"
  std::uint8_t masks;
  double threshold(const bake::MaskThresholds& th) const;  // NaN for "all combined"
};
const std::array<Detector, kNumDetectors>& detectors();

// Sums for one set of valid labels; add() pools pairs pixel-weighted.
struct LabelCounts {
  std::size_t valid = 0;          // valid background labels
  std::size_t scored = 0;         // valid labels with a true surface (EPE is defined)
  double epe_sum_px = 0.0;
  std::size_t above_1px = 0, above_3px = 0;  // among scored, error > 1 / > 3 px
  std::size_t outliers = 0;       // among scored, error > 3 px and > 5 % of the true flow's length (KITTI's Fl-all, D1-all)
  std::size_t bad = 0;            // valid labels that are bad
  std::size_t visible_both = 0;   // background pixels truly visible in both frames
  std::size_t covered = 0;        // of those, valid
  void add(const LabelCounts& other);
};

// NaN where the denominator is 0. Shares in percent.
struct LabelMetrics {
  std::size_t valid_pixels = 0;
  double epe_px = 0.0;
  double above_1px_percent = 0.0, above_3px_percent = 0.0;
  double outlier_percent = 0.0;   // outliers / scored: D1-all of a stereo dataset
  double bad_percent = 0.0;       // of valid labels
  double coverage_percent = 0.0;  // covered / visible_both
};
LabelMetrics label_metrics(const LabelCounts& counts);

struct DetectionCounts {
  std::size_t candidates = 0, bad = 0, caught = 0, caught_bad = 0;
  double precision() const;  // caught_bad / caught, NaN when nothing is caught
  double recall() const;     // caught_bad / bad, NaN when nothing is bad
  void add(const DetectionCounts& other);
};

struct ForegroundCounts {
  std::size_t pixels = 0;     // foreground > 0 in frame i
  std::size_t labelled = 0;   // with a flow value
  std::size_t valid = 0;      // stored valid
  void add(const ForegroundCounts& other);
};

struct PairAudit {
  std::size_t pixels = 0;
  LabelCounts dataset;  // the stored validity (what training reads)
  std::array<LabelCounts, kNumAblationRows> ablation;
  std::array<DetectionCounts, kNumDetectors> detection;
  ForegroundCounts foreground;
  std::size_t labels_without_surface = 0;   // background labels where the truth has no surface
  std::size_t stored_valid_mismatches = 0;  // background pixels where stored valid != all masks
  void add(const PairAudit& other);
};

// labels and truth must share a size (ADF_CHECK).
PairAudit audit_pair(const PairLabels& labels, const TrueLabels& truth, const bake::MaskThresholds& thresholds);

}  // namespace adf::audit
