#include "adf/audit/audit_dataset.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "adf/bake/dataset_writer.h"
#include "adf/bake/disparity_io.h"
#include "adf/bake/flow_io.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/image.h"

namespace adf::audit {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Eigen::MatrixXd read_matrix(const json& j, int rows, int cols, const std::string& file, const std::string& field) {
  const std::string expected = "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " array of numbers";
  if (!j.is_array() || static_cast<int>(j.size()) != rows) throw_input_error(file, field, expected);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    if (!j[r].is_array() || static_cast<int>(j[r].size()) != cols) throw_input_error(file, field, expected);
    for (int c = 0; c < cols; ++c) {
      if (!j[r][c].is_number()) throw_input_error(file, field, expected);
      m(r, c) = j[r][c].get<double>();
    }
  }
  if (!m.allFinite()) throw_input_error(file, field, "expected finite numbers");
  return m;
}

Camera pinhole_from_K(const Eigen::MatrixXd& K, int width, int height, const std::string& file,
                      const std::string& field) {
  if (!(K(0, 0) > 0.0 && K(1, 1) > 0.0) || K(0, 1) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0)
    throw_input_error(file, field, "expected pinhole intrinsics [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0");
  Camera c;
  c.model = CameraModel::Pinhole;
  c.width = width;
  c.height = height;
  c.fx = K(0, 0);
  c.fy = K(1, 1);
  c.cx = K(0, 2);
  c.cy = K(1, 2);
  return c;
}

Rigid3d pose_from_matrix(const Eigen::MatrixXd& m, const std::string& file, const std::string& field) {
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-4 || r.determinant() < 0.0)
    throw_input_error(file, field, "expected a rigid 4x4 transform (orthonormal rotation)");
  return Rigid3d::from_matrix(m);
}

int read_int(const json& entry, const char* key, const std::string& file, const std::string& where) {
  if (!entry.contains(key) || !entry[key].is_number_integer())
    throw_input_error(file, where + "." + key, "expected an integer");
  return entry[key].get<int>();
}

std::vector<float> channel_values(const ImageF& image, int c) {
  std::vector<float> out(static_cast<std::size_t>(image.width) * image.height);
  for (std::size_t p = 0; p < out.size(); ++p) out[p] = image.data[p * image.channels + c];
  return out;
}

std::vector<float> channel_or_throw(const ImageF& image, const std::string& name, const std::string& file) {
  const int c = image.channel(name);
  if (c < 0) throw_input_error(file, "channel " + name, "missing from the mask image");
  return channel_values(image, c);
}

void check_size(const ImageF& image, const DatasetPair& pair, const fs::path& path) {
  if (image.width != pair.width || image.height != pair.height)
    throw_input_error(path.string(), "size",
                      "expected " + std::to_string(pair.width) + "x" + std::to_string(pair.height) +
                          " (manifest), got " + std::to_string(image.width) + "x" +
                          std::to_string(image.height));
}

// Format 3: the mask `name`'s own file, one channel named bake::kDatasetExrChannel.
std::vector<float> mask_file_values(const DatasetPair& pair, const std::string& name) {
  const auto it = pair.mask_files.find(name);
  if (it == pair.mask_files.end())
    throw_input_error("manifest.json", "pairs[" + std::to_string(pair.index) + "].files.masks." + name,
                      "not listed for pair " + pair.id);
  const ImageF image = read_image_float(it->second);
  check_size(image, pair, it->second);
  if (image.channels != 1)
    throw_input_error(it->second.string(), "channels",
                      "expected 1 channel (" + std::string(bake::kDatasetExrChannel) + "), got " +
                          std::to_string(image.channels));
  return channel_or_throw(image, bake::kDatasetExrChannel, it->second.string());
}

// Every listed path, relative to the dataset folder, must exist.
fs::path listed_path(const fs::path& dir, const json& value, const std::string& file,
                     const std::string& field, const std::string& id) {
  if (!value.is_string()) throw_input_error(file, field, "expected a relative path");
  const fs::path path = dir / value.get<std::string>();
  if (!fs::exists(path))
    throw_input_error(path.string(), field, "missing (listed in manifest.json for pair " + id + ")");
  return path;
}

}  // namespace

fs::path DatasetPair::file(const std::string& key) const {
  const auto it = files.find(key);
  if (it == files.end()) throw_input_error("manifest.json", "pairs[" + std::to_string(index) + "].files." + key,
                                           "not listed for pair " + id);
  return it->second;
}

Dataset read_dataset(const fs::path& dir) {
  Dataset d;
  d.dir = dir;
  d.manifest = dir / "manifest.json";
  const std::string file = d.manifest.string();
  if (!fs::exists(d.manifest))
    throw_input_error(file, "file", "missing: expected a dataset folder written by adf bake");
  const json m = json::parse(read_text_file(d.manifest), nullptr, false);
  if (m.is_discarded() || !m.is_object()) throw_input_error(file, "file", "not valid JSON");
  if (!m.contains("pairs") || !m["pairs"].is_array()) throw_input_error(file, "pairs", "expected an array");
  if (m.contains("format") && m["format"].is_object() && m["format"].contains("version")) {
    const json& v = m["format"]["version"];
    if (!v.is_number_integer() || v.get<int>() < 1 || v.get<int>() > bake::kDatasetFormatVersion)
      throw_input_error(file, "format.version",
                        "expected 1.." + std::to_string(bake::kDatasetFormatVersion) +
                            " (a newer adf wrote it?), got " + v.dump());
    d.format_version = v.get<int>();
  }
  if (m.contains("thresholds")) {
    const json& th = m["thresholds"];
    for (const bake::MaskSpec& spec : bake::kMasks) {  // a threshold not stored keeps its default
      const std::string key(spec.key);
      if (!th.contains(key)) continue;
      if (!th[key].is_number()) throw_input_error(file, "thresholds." + key, "expected a number");
      d.thresholds[spec.mask] = th[key].get<float>();
    }
    try {
      d.thresholds.check();
    } catch (const InputError& e) {
      throw_input_error(file, "thresholds", e.what());
    }
  }
  if (m.contains("kind")) {
    if (!m["kind"].is_string() || (m["kind"] != "flow" && m["kind"] != "stereo"))
      throw_input_error(file, "kind", "expected \"flow\" or \"stereo\", got " + m["kind"].dump());
    d.kind = m["kind"].get<std::string>();
  }
  const bool stereo = d.kind == "stereo";
  // The keys of the two views: frames i and j of a pair, the left and right views of a stereo sample.
  const char* k_i = stereo ? "K" : "K_i";
  const char* k_j = stereo ? "K" : "K_j";
  const char* pose_i = stereo ? "cam_from_world_left" : "cam_from_world_i";
  const char* pose_j = stereo ? "cam_from_world_right" : "cam_from_world_j";
  if (m.contains("foreground_pieces") && m["foreground_pieces"].is_number_integer())
    d.foreground_pieces = m["foreground_pieces"].get<int>();

  for (std::size_t k = 0; k < m["pairs"].size(); ++k) {
    const json& e = m["pairs"][k];
    const std::string where = "pairs[" + std::to_string(k) + "]";
    if (!e.is_object()) throw_input_error(file, where, "expected an object");
    DatasetPair p;
    p.index = static_cast<int>(k);
    p.format_version = d.format_version;
    if (!e.contains("id") || !e["id"].is_string()) throw_input_error(file, where + ".id", "expected a string");
    p.id = e["id"].get<std::string>();
    p.width = read_int(e, "width", file, where);
    p.height = read_int(e, "height", file, where);
    if (p.width < 1 || p.height < 1 || p.width > 16384 || p.height > 16384)
      throw_input_error(file, where + ".width/height", "expected 1..16384");
    for (const char* key : {k_i, k_j, pose_i, pose_j})
      if (!e.contains(key)) throw_input_error(file, where + "." + key, "missing");
    const auto camera = [&](const char* key) {
      return pinhole_from_K(read_matrix(e[key], 3, 3, file, where + "." + key), p.width, p.height, file, where + "." + key);
    };
    const auto pose = [&](const char* key) {
      return pose_from_matrix(read_matrix(e[key], 4, 4, file, where + "." + key), file, where + "." + key);
    };
    p.camera_i = camera(k_i);
    p.camera_j = camera(k_j);
    p.cam_from_world_i = pose(pose_i);
    p.cam_from_world_j = pose(pose_j);
    p.stereo = stereo;
    if (stereo) {
      if (!e.contains("baseline") || !e["baseline"].is_number() || !(e["baseline"].get<double>() > 0.0))
        throw_input_error(file, where + ".baseline", "expected a positive number");
      p.baseline = e["baseline"].get<double>();
    }
    if (!e.contains("files") || !e["files"].is_object()) throw_input_error(file, where + ".files", "expected an object");
    for (const auto& [key, value] : e["files"].items()) {
      const std::string field = where + ".files." + key;
      if (key == "masks" && value.is_object()) {  // format 3: one file a mask
        for (const auto& [name, mask] : value.items())
          p.mask_files[name] = listed_path(dir, mask, file, field + "." + name, p.id);
      } else {
        p.files[key] = listed_path(dir, value, file, field, p.id);
      }
    }
    d.pairs.push_back(std::move(p));
  }
  return d;
}

PairLabels read_pair_labels(const DatasetPair& pair) {
  PairLabels l;
  l.width = pair.width;
  l.height = pair.height;
  const fs::path flo = pair.file(pair.stereo ? "disparity_pfm_left" : "flow_flo");
  l.flow = pair.stereo ? bake::disparity_flow(bake::read_disparity_pfm(flo), -1.0f) : bake::read_flow_flo(flo);
  if (l.flow.width != pair.width || l.flow.height != pair.height)
    throw_input_error(flo.string(), "size", "expected " + std::to_string(pair.width) + "x" + std::to_string(pair.height) +
                                                " (manifest), got " + std::to_string(l.flow.width) + "x" +
                                                std::to_string(l.flow.height));
  l.flow.ensure_valid_mask();
  const auto stored = [&](const bake::MaskSpec& spec) { return spec.since_format <= pair.format_version; };
  if (!pair.mask_files.empty()) {  // format 3: one single-channel file a mask
    for (const bake::MaskSpec& spec : bake::kMasks)
      if (stored(spec)) l.metric(spec.mask) = mask_file_values(pair, std::string(spec.channel));
    l.foreground = mask_file_values(pair, std::string(bake::kMaskChannelNames[bake::kForegroundChannel]));
    l.stored_valid = mask_file_values(pair, std::string(bake::kMaskChannelNames[bake::kValidChannel]));
    return l;
  }
  // Formats 1 and 2: every mask a channel of masks/<id>.exr.
  const fs::path masks_path = pair.file("masks");
  const ImageF masks = read_image_float(masks_path);
  check_size(masks, pair, masks_path);
  for (const bake::MaskSpec& spec : bake::kMasks)
    if (stored(spec)) l.metric(spec.mask) = channel_or_throw(masks, std::string(spec.channel), masks_path.string());
  l.foreground = channel_or_throw(masks, std::string(bake::kMaskChannelNames[bake::kForegroundChannel]), masks_path.string());
  l.stored_valid = channel_or_throw(masks, std::string(bake::kMaskChannelNames[bake::kValidChannel]), masks_path.string());
  return l;
}

}  // namespace adf::audit
