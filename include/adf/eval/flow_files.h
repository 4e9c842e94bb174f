#pragma once
// Flow files in a folder and their pairing by name.
//
// A flow file is a KITTI 16-bit PNG (.png), a Middlebury .flo or a PFM (.pfm), the extension
// matched case-insensitively; other files (and sub-folders) are ignored. A disparity file
// (LabelKind::kDisparity) is a KITTI disparity PNG (.png) or a 1-channel PFM (.pfm)
// (bake/disparity_io.h), read as the flow (d, 0) with its validity. Files are keyed by
// their name without the extension, so pred/000001_10.png pairs with gt/000001_10.flo.
// Two flow files with the same key in one folder (a.png and a.flo) are an InputError, as is
// a folder that is missing, not a folder, or holds no flow file.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "adf/bake/flow_field.h"

namespace adf::eval {

enum class LabelKind { kFlow, kDisparity };

bool is_flow_file(const std::filesystem::path& path, LabelKind kind = LabelKind::kFlow);

// Reads a flow file by its extension (bake/flow_io.h readers).
bake::FlowField read_flow_file(const std::filesystem::path& path, LabelKind kind = LabelKind::kFlow);

// key (file name without extension) -> path, sorted by key.
std::map<std::string, std::filesystem::path> list_flow_files(const std::filesystem::path& dir,
                                                             LabelKind kind = LabelKind::kFlow);

struct FlowFilePair {
  std::string name;  // the shared key
  std::filesystem::path pred;
  std::filesystem::path gt;
};

// Every key must be in both folders; otherwise an InputError names the unpaired files
// (the first few of each side and how many in all).
std::vector<FlowFilePair> pair_flow_files(const std::filesystem::path& pred_dir,
                                          const std::filesystem::path& gt_dir, LabelKind kind = LabelKind::kFlow);

}  // namespace adf::eval
