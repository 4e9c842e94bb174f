#pragma once
// The per-sample part of a baked dataset (dataset_writer.h), private to the writer: a flow pair's
// files (flow_layout.cpp, docs/format.md) or a stereo sample's (stereo_layout.cpp). bake_dataset
// samples the poses, runs the pipeline, writes each sample's files and then its entry, and
// rebuilds manifest.json; a layout bakes one job into its files and its manifest entry.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "adf/bake/bake_pair.h"
#include "adf/bake/dataset_writer.h"
#include "adf/bake/pair_job.h"
#include "adf/bake/pair_renderer.h"
#include "adf/core/image.h"

namespace adf::bake {

// A sample ready to be written: its files, each written atomically by one call (the calls run in
// parallel), and its manifest entry, written after them.
struct PendingSample {
  std::string id;
  std::vector<std::function<void(const std::filesystem::path& out_dir)>> writes;
  nlohmann::json entry;
};

struct SampleLayout {
  const char* kind;                  // manifest.json's "kind": "flow" or "stereo"
  std::vector<std::string> folders;  // created in the dataset folder
  // The entry's "files" of sample `id`: paths relative to the dataset folder (nested objects
  // allowed); a sample is complete when its entry lists exactly these and each exists.
  std::function<nlohmann::json(const std::string& id)> files;
  std::function<PendingSample(const PairRenderer&, PairJob&, const BakeOptions&)> bake;
};

SampleLayout flow_layout();
SampleLayout stereo_layout();

// Shared by the layouts.
nlohmann::json matrix_json(const Eigen::MatrixXd& m);
// Channel c of `image` as a single-channel image named kDatasetExrChannel.
ImageF exr_plane(const ImageF& image, int c);
// The mask files masks/<id>_<name>.exr by name (kMaskChannelNames), and their writes.
nlohmann::json mask_files_json(const std::string& id);
void add_mask_writes(PendingSample& sample, std::shared_ptr<const BakedPair> baked);
// The entry's "statistics" of a baked pair's masks: the mean of each mask channel over its finite
// values, valid_fraction and quality (docs/format.md).
nlohmann::json mask_statistics(const BakedPair& baked);

}  // namespace adf::bake
