#include "sample_layout.h"

#include <cmath>
#include <memory>

namespace adf::bake {

namespace fs = std::filesystem;
using nlohmann::json;

json matrix_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

ImageF exr_plane(const ImageF& image, int c) {
  ImageF plane(image.width, image.height, 1);
  plane.channel_names = {kDatasetExrChannel};
  for (std::size_t p = 0; p < plane.data.size(); ++p)
    plane.data[p] = image.data[p * static_cast<std::size_t>(image.channels) + static_cast<std::size_t>(c)];
  return plane;
}

json mask_files_json(const std::string& id) {
  json masks = json::object();
  for (int c = 0; c < kMaskChannels; ++c) {
    const std::string name(kMaskChannelNames[c]);
    masks[name] = "masks/" + id + "_" + name + ".exr";
  }
  return masks;
}

void add_mask_writes(PendingSample& sample, std::shared_ptr<const BakedPair> baked) {
  const json masks = mask_files_json(sample.id);
  for (int c = 0; c < kMaskChannels; ++c) {
    const std::string path = masks[std::string(kMaskChannelNames[c])].get<std::string>();
    sample.writes.push_back([baked, path, c](const fs::path& out) { write_exr(out / path, exr_plane(baked->masks, c)); });
  }
}

json mask_statistics(const BakedPair& baked) {
  const size_t n = baked.flow.num_pixels();
  double sums[kMaskChannels] = {};
  size_t counts[kMaskChannels] = {};
  double ssim_valid = 0.0;
  size_t n_valid = 0;
  for (size_t p = 0; p < n; ++p) {
    const float* m = baked.masks.data.data() + p * kMaskChannels;
    for (int c = 0; c < kMaskChannels; ++c)
      if (std::isfinite(m[c])) sums[c] += static_cast<double>(m[c]), ++counts[c];
    if (baked.flow.valid[p]) ssim_valid += static_cast<double>(m[static_cast<int>(Mask::kSsim)]), ++n_valid;
  }
  json stats;
  for (int c = 0; c < kMaskChannels; ++c)
    stats["mean_" + baked.masks.channel_names[c]] = counts[c] > 0 ? sums[c] / static_cast<double>(counts[c]) : 0.0;
  const double valid_fraction = static_cast<double>(n_valid) / static_cast<double>(n);
  stats["valid_fraction"] = valid_fraction;
  // Valid share times the mean SSIM of the kept pixels: high when much is kept and it matches.
  stats["quality"] = n_valid > 0 ? valid_fraction * (1.0 - ssim_valid / static_cast<double>(n_valid)) : 0.0;
  return stats;
}

}  // namespace adf::bake
