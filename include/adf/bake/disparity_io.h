#pragma once
// Disparity files as stereo training code reads them (disparity.h has the convention).
//
// KITTI 2015 disparity PNG (disp_occ_0/, disp_occ_1/): one uint16 channel, d * 256 rounded to
// the nearest 1/256 px, 0 = invalid. A valid disparity is clamped to [1, 65535] / 256 =
// [kKittiMinDisparityPx, kKittiMaxDisparityPx] (a valid pixel never reads back as invalid); an
// invalid or non-finite one is written as 0. KITTI's devkit and torchvision read d = value / 256.
//
// PFM (SceneFlow's convention): 'Pf', one float32 channel, the disparity in px, rows from the
// bottom row up (flow_io.h's write_pfm). Pixels without a value are written as kUnknownFlowPx
// (1e10) and read back as invalid, as the flow files' unknown value (|d| >= 1e9 or non-finite);
// dense readers (d < 512 valid, RAFT-Stereo's) then drop them too.
//
// Readers throw InputError naming the file; writers are atomic.
#include <filesystem>

#include "adf/bake/disparity.h"

namespace adf::bake {

inline constexpr float kKittiMinDisparityPx = 1.0f / 256.0f;
inline constexpr float kKittiMaxDisparityPx = 65535.0f / 256.0f;

void write_disparity_kitti_png(const std::filesystem::path& path, const DisparityMap& disparity);
DisparityMap read_disparity_kitti_png(const std::filesystem::path& path);  // always has a valid mask

void write_disparity_pfm(const std::filesystem::path& path, const DisparityMap& disparity);
DisparityMap read_disparity_pfm(const std::filesystem::path& path);  // needs a 1-channel 'Pf' file

}  // namespace adf::bake
