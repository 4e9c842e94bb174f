#pragma once
// Optical-flow files as the common training code (RAFT, ptlflow) reads them.
//
// KITTI 16-bit PNG: R = u * 64 + 2^15, G = v * 64 + 2^15, B = valid (0/1), uint16, in the file's
// RGB order (RAFT reads it with cv2 as BGR and reverses to RGB; OpenImageIO gives file order).
// Values are rounded to the nearest 1/64 px (error <= 1/128 px) and clamped to the representable
// range [kKittiMinFlowPx, kKittiMaxFlowPx] = [-512, 511.984375] px; a non-finite flow is written
// as 0 and invalid. RAFT's own writer truncates instead of rounding; its reader is unaffected.
//
// Middlebury .flo: float32 magic 202021.25, int32 width, int32 height, then float32 (u, v)
// interleaved, row-major, top row first, little-endian. The format has no validity channel:
// invalid pixels are written as kUnknownFlowPx (1e10), above Middlebury's "unknown flow"
// threshold (1e9) and outside RAFT's |flow| < 1000 validity test for dense datasets. On reading,
// a pixel with |u| or |v| >= 1e9 or non-finite becomes invalid (a mask is added only then); the
// values themselves are returned as stored.
//
// PFM: "PF" (3 channels) or "Pf" (1 channel), "width height", scale (negative = little-endian,
// positive = big-endian), then float32 rows from the bottom row to the top row. Flow uses 'PF'
// with (u, v) in the first two channels, as RAFT's and ptlflow's readers take them; the third
// channel holds the validity (1/0) for viewers, while readers (theirs and ours) ignore it and
// use the same unknown-flow encoding as .flo. We write little-endian (scale -1).
//
// Readers throw InputError naming the file on a missing file, wrong magic, a malformed header,
// truncated or oversized data. Writers are atomic.
#include <filesystem>

#include "adf/bake/flow_field.h"
#include "adf/core/image.h"

namespace adf::bake {

inline constexpr float kKittiMinFlowPx = -512.0f;             // (0 - 2^15) / 64
inline constexpr float kKittiMaxFlowPx = 32767.0f / 64.0f;    // (65535 - 2^15) / 64
inline constexpr float kFloMagic = 202021.25f;
inline constexpr float kUnknownFlowPx = 1e10f;                // written for invalid pixels
inline constexpr float kUnknownFlowThresholdPx = 1e9f;        // Middlebury UNKNOWN_FLOW_THRESH

void write_flow_kitti_png(const std::filesystem::path& path, const FlowField& flow);
FlowField read_flow_kitti_png(const std::filesystem::path& path);  // always has a valid mask

void write_flow_flo(const std::filesystem::path& path, const FlowField& flow);
FlowField read_flow_flo(const std::filesystem::path& path);

void write_flow_pfm(const std::filesystem::path& path, const FlowField& flow);
FlowField read_flow_pfm(const std::filesystem::path& path);  // needs a 3-channel 'PF' file

// Generic PFM for 1- or 3-channel float images (depth, tau, flow), rows top-first in memory.
void write_pfm(const std::filesystem::path& path, const ImageF& image);
ImageF read_pfm(const std::filesystem::path& path);

}  // namespace adf::bake
