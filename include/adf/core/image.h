#pragma once
// Images in memory and on disk. Photos are kept compactly as 8-bit RGB; float images (depth,
// masks) as planar-free interleaved float32. All writers are atomic: the file appears complete
// under its final name or not at all.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace adf {

struct Image8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, interleaved RGB, size width * height * 3

  Image8() = default;
  Image8(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0) {}
  std::uint8_t* pixel(int x, int y) { return rgb.data() + (static_cast<size_t>(y) * width + x) * 3; }
  const std::uint8_t* pixel(int x, int y) const {
    return rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
  }
  Eigen::Vector3f color(int x, int y) const {  // in [0, 1]
    const std::uint8_t* p = pixel(x, y);
    return Eigen::Vector3f(p[0], p[1], p[2]) / 255.0f;
  }
};

struct ImageF {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<float> data;  // row-major, interleaved, size width * height * channels
  // Optional channel names, e.g. {"Z"}. EXR stores channels sorted by name, so an image read
  // back may list them in another order than written: look channels up by name.
  std::vector<std::string> channel_names;

  ImageF() = default;
  ImageF(int w, int h, int c) : width(w), height(h), channels(c), data(static_cast<size_t>(w) * h * c, 0.f) {}
  float& at(int x, int y, int c = 0) { return data[(static_cast<size_t>(y) * width + x) * channels + c]; }
  float at(int x, int y, int c = 0) const {
    return data[(static_cast<size_t>(y) * width + x) * channels + c];
  }
  int channel(const std::string& name) const {  // index of a named channel, -1 when absent
    for (size_t i = 0; i < channel_names.size(); ++i)
      if (channel_names[i] == name) return static_cast<int>(i);
    return -1;
  }
};

struct ImageReadOptions {
  Eigen::Vector3f background = Eigen::Vector3f::Ones();  // RGBA is composited over this
  int downscale = 1;  // integer box-filter downscale (1 = none)
};

// Reads any format OpenImageIO reads into 8-bit RGB (grey is expanded, alpha composited over the
// background, 16-bit / float converted). Throws InputError naming the file when it is missing
// or unreadable.
Image8 read_image_rgb8(const std::filesystem::path& path, const ImageReadOptions& options = {});
// The same, and the image's alpha (w * h values, downscaled like the colours) in `alpha`; alpha
// is left empty when the file has no alpha channel.
Image8 read_image_rgb8(const std::filesystem::path& path, const ImageReadOptions& options,
                       std::vector<std::uint8_t>& alpha);
// Resolution of an image file without decoding pixels (throws InputError like read_image_rgb8).
Eigen::Vector2i read_image_size(const std::filesystem::path& path);
ImageF read_image_float(const std::filesystem::path& path);

// zlib level of every PNG adf writes: 3 instead of libpng's default 6. Measured on bake outputs
// at 640x480 (a frame, the KITTI flow, the viz): 2.3-3.4x faster to write, 7-19% larger files.
inline constexpr int kPngCompressionLevel = 3;

void write_png(const std::filesystem::path& path, const Image8& image);
void write_exr(const std::filesystem::path& path, const ImageF& image);  // float32 EXR

// Integer box-filter downscale of an 8-bit image (the size rounds down).
Image8 downscale_box(const Image8& image, int factor);
// The same for one 8-bit channel of width x height values.
std::vector<std::uint8_t> downscale_box(const std::vector<std::uint8_t>& channel, int width, int height, int factor);

}  // namespace adf
