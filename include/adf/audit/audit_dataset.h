#pragma once
// Reading a baked dataset (docs/format.md) for the audit and the report: manifest.json, and per
// pair the unfiltered flow (flow/<id>.flo) and the mask channels: one file a mask
// (masks/<id>_<name>.exr, format 3) or one multi-channel masks/<id>.exr (formats 1 and 2).
// A stereo dataset ("kind": "stereo") is read as pairs whose frame i is the left view and frame
// j the right view (K for both, cam_from_world_left / _right), the flow being the left view's
// (-d, 0) from its unfiltered PFM disparity.
// Every problem is an InputError naming the file: no manifest, a malformed entry, a listed file
// that is missing, a flow or mask image whose size differs from the entry's width x height.
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "adf/bake/flow_field.h"
#include "adf/bake/masks.h"
#include "adf/core/camera.h"
#include "adf/core/pose.h"

namespace adf::audit {

struct DatasetPair {
  std::string id;
  int index = 0;  // position in manifest.json's "pairs"
  int width = 0, height = 0;
  Camera camera_i, camera_j;  // pinhole, from K_i / K_j
  Rigid3d cam_from_world_i, cam_from_world_j;
  std::map<std::string, std::filesystem::path> files;  // key -> absolute path (files exist)
  // Format 3: files.masks is an object, mask name -> its single-channel EXR (absolute, exists).
  // Empty for formats 1 and 2, whose files["masks"] holds every mask channel.
  std::map<std::string, std::filesystem::path> mask_files;
  int format_version = 1;  // the manifest's format.version: which masks it stores
  bool stereo = false;     // a stereo sample (frame i = left, j = right)
  double baseline = 0.0;   // stereo: b, input units
  std::filesystem::path file(const std::string& key) const;  // InputError when not listed
};

struct Dataset {
  std::filesystem::path dir;
  std::filesystem::path manifest;  // dir / manifest.json
  int format_version = 1;          // manifest.json's format.version (1 when absent)
  std::string kind = "flow";       // manifest.json's kind: "flow" (also when absent) or "stereo"
  bake::MaskThresholds thresholds;
  int foreground_pieces = 0;
  std::vector<DatasetPair> pairs;
};

// Reads and checks manifest.json (every listed file must exist; format versions 1 to
// bake::kDatasetFormatVersion).
Dataset read_dataset(const std::filesystem::path& dir);

// What the dataset says about one pair, per pixel of frame i.
struct PairLabels {
  int width = 0, height = 0;
  bake::FlowField flow;  // the unfiltered .flo; valid = the pixel has a label value
  // Each mask's stored metric, by bake::Mask; empty for a mask newer than the dataset's format
  // (MaskSpec::since_format: format 1 has no M_mb).
  std::array<std::vector<float>, bake::kNumMasks> metrics;
  std::vector<float> foreground, stored_valid;
  const std::vector<float>& metric(bake::Mask m) const { return metrics[static_cast<int>(m)]; }
  std::vector<float>& metric(bake::Mask m) { return metrics[static_cast<int>(m)]; }
};

// Reads flow_flo (stereo: disparity_pfm_left as the flow (-d, 0)) and masks of a pair; InputError on a size mismatch or a missing channel.
PairLabels read_pair_labels(const DatasetPair& pair);

}  // namespace adf::audit
