#pragma once
// The label masks, one row each. The bake (combine_masks, BakedPair::masks), the dataset writer
// and reader, the audit, the report, the validation record and the CLI's threshold options take
// every mask's name, channel, threshold key and flag, default, rejecting side and histogram range
// from this table. Adding a mask is a row here plus the code that computes its metric
// (bake_pair.cpp), which fills its span of MaskInputs and its channel of BakedPair::masks.
//
// What each metric measures and why is in masks.h and docs/format.md.
#include <array>
#include <cstdint>
#include <string_view>

namespace adf::bake {

// A mask's index in kMasks, its channel in BakedPair::masks and its bit (mask_bit) in
// MaskResult::rejected.
enum class Mask : int { kOcc = 0, kSsim, kConf, kDc, kMb };
inline constexpr int kNumMasks = 5;

// Which side of its threshold rejects a label; a NaN metric always rejects.
enum class Reject : std::uint8_t {
  kAtOrAbove,  // larger is worse: kept when metric < threshold
  kAtOrBelow,  // smaller is worse: kept when metric > threshold
};

inline constexpr float kMaxMotionBoundaryPx = 1e6f;

struct MaskSpec {
  Mask mask;
  std::string_view label;    // the paper's name, in the audit and the report: "M_occ"
  std::string_view channel;  // the dataset's mask file masks/<id>_<channel>.exr (and EXR channel)
  std::string_view key;      // the threshold's key in manifest.json, audit.json, validation.json
  std::string_view flag;     // the threshold's option of adf bake / run / batch / validate
  float default_threshold;
  float max_threshold;       // a threshold must lie in (0, max_threshold]
  Reject reject;
  std::string_view unit;     // of the metric and its threshold: "" or "px"
  double histogram_max;      // the report's histogram spans [0, histogram_max]; 0: [0, min(5 x threshold, max_threshold)]
  int since_format;          // the first dataset format version (dataset_writer.h) that stores it
  std::string_view help;     // one line: --help and docs/cli.md
};

inline constexpr std::array<MaskSpec, kNumMasks> kMasks = {{
    {Mask::kOcc, "M_occ", "AO", "occ", "--th-occ", 0.3f, 1.0f, Reject::kAtOrAbove, "", 1.0, 1,
     "AO_occ threshold: ambient occlusion along frame j's ray to the point (occluded when >=)"},
    {Mask::kSsim, "M_ssim", "M_ssim", "ssim", "--th-ssim", 0.1f, 2.0f, Reject::kAtOrAbove, "", 1.0, 1,
     "M_ssim threshold: 1 - SSIM of frame i and frame j warped to i"},
    {Mask::kConf, "M_conf", "M_conf", "conf", "--th-conf", 0.3f, 1.0f, Reject::kAtOrAbove, "", 1.0, 1,
     "M_conf threshold: (t_h - t_l) / (t_h + t_l) of frame i's ray weight quantiles 0.1 and 0.9"},
    {Mask::kDc, "M_dc", "M_dc", "dc", "--th-dc", 0.01f, 1.0f, Reject::kAtOrAbove, "", 0.0, 1,
     "M_dc threshold: |Z_j' - Z_i'| / (Z_j' + Z_i'), frame j's depth against frame i's point"},
    {Mask::kMb, "M_mb", "M_mb", "mb", "--th-mb", 3.0f, kMaxMotionBoundaryPx, Reject::kAtOrAbove, "px", 0.0, 2,
     "M_mb threshold, px: rejected when a 4-neighbour's flow differs by at least this (1e6: off)"},
}};

constexpr Mask mask_at(int index) { return static_cast<Mask>(index); }

// Rejection bits of MaskResult::rejected: bit k for kMasks[k], then the target leaving frame j.
constexpr std::uint8_t mask_bit(Mask m) { return static_cast<std::uint8_t>(1u << static_cast<int>(m)); }
inline constexpr std::uint8_t kAllMaskBits = static_cast<std::uint8_t>((1u << kNumMasks) - 1u);
inline constexpr std::uint8_t kRejectOutOfFrame = static_cast<std::uint8_t>(1u << kNumMasks);
static_assert(kNumMasks < 8, "mask bits and the out-of-frame bit share a byte");

// The channels of BakedPair::masks (and the mask files of a dataset): each mask's metric in
// table order, then the foreground pieces' alpha and the final validity.
inline constexpr int kForegroundChannel = kNumMasks;
inline constexpr int kValidChannel = kNumMasks + 1;
inline constexpr int kMaskChannels = kNumMasks + 2;
inline constexpr std::array<std::string_view, kMaskChannels> kMaskChannelNames = [] {
  std::array<std::string_view, kMaskChannels> names{};
  for (int k = 0; k < kNumMasks; ++k) names[k] = kMasks[k].channel;
  names[kForegroundChannel] = "foreground";
  names[kValidChannel] = "valid";
  return names;
}();

namespace detail {
constexpr bool mask_table_is_consistent() {
  for (int k = 0; k < kNumMasks; ++k) {
    const MaskSpec& s = kMasks[k];
    if (static_cast<int>(s.mask) != k) return false;  // rows in enum order
    if (!(s.default_threshold > 0.0f && s.default_threshold <= s.max_threshold)) return false;
    if (s.since_format < 1 || s.label.empty() || s.channel.empty() || s.key.empty() || s.flag.empty()) return false;
    for (int o = 0; o < k; ++o)
      if (kMasks[o].channel == s.channel || kMasks[o].key == s.key || kMasks[o].flag == s.flag) return false;
  }
  return true;
}
}  // namespace detail
static_assert(detail::mask_table_is_consistent(), "kMasks: rows out of order, a bad default or a repeated name");

// Thresholds of every mask, indexed by Mask; the table's defaults unless set.
struct MaskThresholds {
  std::array<float, kNumMasks> value = [] {
    std::array<float, kNumMasks> v{};
    for (int k = 0; k < kNumMasks; ++k) v[k] = kMasks[k].default_threshold;
    return v;
  }();
  float& operator[](Mask m) { return value[static_cast<int>(m)]; }
  float operator[](Mask m) const { return value[static_cast<int>(m)]; }
  void check() const;  // InputError unless each threshold is in (0, its max_threshold]
};

// Whether a mask keeps a label with this metric value (false for NaN).
constexpr bool mask_keeps(const MaskSpec& spec, float metric, float threshold) {
  return spec.reject == Reject::kAtOrAbove ? metric < threshold : metric > threshold;
}

}  // namespace adf::bake
