#include "adf/audit/png_data_uri.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace adf::audit {

std::string encode_png(const Image8& image) {
  if (image.width < 1 || image.height < 1) throw std::runtime_error("encode_png: empty image");
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  auto out = OIIO::ImageOutput::create("image.png", &proxy);
  if (!out) throw std::runtime_error("encode_png: no PNG writer: " + OIIO::geterror());
  const OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  if (!out->open("image.png", spec) || !out->write_image(OIIO::TypeDesc::UINT8, image.rgb.data()) || !out->close())
    throw std::runtime_error("encode_png: " + out->geterror());
  return std::string(bytes.begin(), bytes.end());
}

std::string base64_encode(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{static_cast<unsigned char>(bytes[i])} << 16) |
                            (std::uint32_t{static_cast<unsigned char>(bytes[i + 1])} << 8) |
                            std::uint32_t{static_cast<unsigned char>(bytes[i + 2])};
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = std::uint32_t{static_cast<unsigned char>(bytes[i])} << 16;
    if (rest == 2) v |= std::uint32_t{static_cast<unsigned char>(bytes[i + 1])} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string png_data_uri(const Image8& image) { return "data:image/png;base64," + base64_encode(encode_png(image)); }

Image8 thumbnail(const Image8& image, int target_width) {
  const int target = std::max(1, target_width);
  const int factor = std::max(1, (image.width + target - 1) / target);
  return factor == 1 ? image : downscale_box(image, factor);
}

}  // namespace adf::audit
