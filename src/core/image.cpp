#include "adf/core/image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/png_chunks.h"

namespace adf {
namespace {

// decode: the caller reads the pixels (damaged PNGs are caught first, png_chunks.h).
std::unique_ptr<OIIO::ImageInput> open_input(const std::filesystem::path& path, bool decode) {
  if (!std::filesystem::exists(path)) throw_input_error(path.string(), "", "image file does not exist");
  if (decode) check_png_chunks(path);
  OIIO::ImageSpec config;
  // Keep PNG/TIFF alpha straight (unassociated) so compositing below is the textbook formula.
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path.string(), &config);
  if (!in) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "unknown format";
    throw_input_error(path.string(), "", "unreadable image (" + why + ")");
  }
  return in;
}

std::uint8_t to_u8(float v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0f), 0L, 255L));
}

}  // namespace

Eigen::Vector2i read_image_size(const std::filesystem::path& path) {
  auto in = open_input(path, false);
  const OIIO::ImageSpec& spec = in->spec();
  return {spec.width, spec.height};
}

Image8 read_image_rgb8(const std::filesystem::path& path, const ImageReadOptions& options) {
  std::vector<std::uint8_t> alpha;
  return read_image_rgb8(path, options, alpha);
}

Image8 read_image_rgb8(const std::filesystem::path& path, const ImageReadOptions& options,
                       std::vector<std::uint8_t>& alpha_out) {
  ADF_CHECK(options.downscale >= 1, "downscale must be >= 1");
  auto in = open_input(path, true);
  const OIIO::ImageSpec spec = in->spec();
  const int w = spec.width, h = spec.height, nc = spec.nchannels;
  if (w <= 0 || h <= 0 || nc <= 0) throw_input_error(path.string(), "", "image has no pixels");
  std::vector<std::uint8_t> raw(static_cast<size_t>(w) * h * nc);
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, raw.data())) {
    throw_input_error(path.string(), "", "unreadable image (" + in->geterror() + ")");
  }
  in->close();

  const int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : (nc == 4 ? 3 : (nc == 2 ? 1 : -1));
  const int colour_channels = (alpha >= 0 ? nc - 1 : nc);
  Image8 rgb(w, h);
  alpha_out.clear();
  if (alpha >= 0) alpha_out.resize(static_cast<size_t>(w) * h);
  for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) {
    const std::uint8_t* src = raw.data() + i * nc;
    std::uint8_t* dst = rgb.rgb.data() + i * 3;
    for (int c = 0; c < 3; ++c) {
      const int sc = colour_channels >= 3 ? c : 0;  // grey expands to RGB
      dst[c] = src[sc < alpha || alpha < 0 ? sc : sc + 1];
    }
    if (alpha >= 0) {
      alpha_out[i] = src[alpha];
      const float a = src[alpha] / 255.0f;
      for (int c = 0; c < 3; ++c)
        dst[c] = to_u8(dst[c] / 255.0f * a + options.background[c] * (1.0f - a));
    }
  }
  if (options.downscale > 1 && !alpha_out.empty()) alpha_out = downscale_box(alpha_out, w, h, options.downscale);
  return options.downscale > 1 ? downscale_box(rgb, options.downscale) : rgb;
}

ImageF read_image_float(const std::filesystem::path& path) {
  auto in = open_input(path, true);
  const OIIO::ImageSpec spec = in->spec();
  ImageF img(spec.width, spec.height, spec.nchannels);
  img.channel_names = spec.channelnames;
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.data.data())) {
    throw_input_error(path.string(), "", "unreadable image (" + in->geterror() + ")");
  }
  return img;
}

void write_png(const std::filesystem::path& path, const Image8& image) {
  ADF_CHECK(image.rgb.size() == static_cast<size_t>(image.width) * image.height * 3, "image size");
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out) throw std::runtime_error("cannot create PNG writer for " + path.string());
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("png:compressionLevel", kPngCompressionLevel);
    if (!out->open(tmp.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, image.rgb.data()) ||
        !out->close()) {
      throw std::runtime_error("cannot write " + path.string() + ": " + out->geterror());
    }
  });
}

void write_exr(const std::filesystem::path& path, const ImageF& image) {
  ADF_CHECK(image.data.size() == static_cast<size_t>(image.width) * image.height * image.channels,
            "image size");
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out) throw std::runtime_error("cannot create EXR writer for " + path.string());
    OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT);
    if (static_cast<int>(image.channel_names.size()) == image.channels) spec.channelnames = image.channel_names;
    spec.attribute("compression", "zip");
    // OpenImageIO stamps the current time (capDate) otherwise: keep outputs byte-reproducible.
    spec.attribute("DateTime", "1970:01:01 00:00:00");
    if (!out->open(tmp.string(), spec) || !out->write_image(OIIO::TypeDesc::FLOAT, image.data.data()) ||
        !out->close()) {
      throw std::runtime_error("cannot write " + path.string() + ": " + out->geterror());
    }
  });
}

Image8 downscale_box(const Image8& image, int factor) {
  ADF_CHECK(factor >= 1, "downscale factor must be >= 1");
  if (factor == 1) return image;
  Image8 out(image.width / factor, image.height / factor);
  const float inv = 1.0f / static_cast<float>(factor * factor);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      float sum[3] = {0.f, 0.f, 0.f};
      for (int dy = 0; dy < factor; ++dy)
        for (int dx = 0; dx < factor; ++dx) {
          const std::uint8_t* p = image.pixel(x * factor + dx, y * factor + dy);
          for (int c = 0; c < 3; ++c) sum[c] += p[c];
        }
      std::uint8_t* o = out.pixel(x, y);
      for (int c = 0; c < 3; ++c) o[c] = to_u8(sum[c] * inv / 255.0f);
    }
  }
  return out;
}

std::vector<std::uint8_t> downscale_box(const std::vector<std::uint8_t>& channel, int width, int height, int factor) {
  ADF_CHECK(factor >= 1, "downscale factor must be >= 1");
  ADF_CHECK(channel.size() == static_cast<size_t>(width) * static_cast<size_t>(height), "channel size");
  if (factor == 1) return channel;
  const int w = width / factor, h = height / factor;
  std::vector<std::uint8_t> out(static_cast<size_t>(w) * static_cast<size_t>(h));
  const float inv = 1.0f / static_cast<float>(factor * factor);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float sum = 0.0f;
      for (int dy = 0; dy < factor; ++dy)
        for (int dx = 0; dx < factor; ++dx)
          sum += channel[static_cast<size_t>(y * factor + dy) * static_cast<size_t>(width) +
                         static_cast<size_t>(x * factor + dx)];
      out[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)] = to_u8(sum * inv / 255.0f);
    }
  return out;
}

}  // namespace adf
