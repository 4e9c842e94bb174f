#pragma once
// 16-bit PNG files of the label formats (KITTI flow, KITTI disparity): private to flow_io.cpp
// and disparity_io.cpp.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace adf::bake {

// width x height x channels uint16 values, interleaved, row-major; written atomically.
void write_png16(const std::filesystem::path& path, int width, int height, int channels,
                 const std::vector<std::uint16_t>& pixels);

struct Png16 {
  int width = 0, height = 0;
  std::vector<std::uint16_t> pixels;  // width x height x the channels read, interleaved
};
// Reads the first `channels` channels of a 16-bit PNG holding `channels` or `channels + 1`
// (alpha) channels. InputError naming the file unless it is one: `kind` names what was expected
// ("KITTI flow PNG"), `channel_text` the channels ("3 channels (u, v, valid)").
Png16 read_png16(const std::filesystem::path& path, int channels, const std::string& kind,
                 const std::string& channel_text);

}  // namespace adf::bake
