#include "png16.h"

#include <OpenImageIO/imageio.h>

#include <stdexcept>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/image.h"
#include "adf/core/png_chunks.h"

namespace adf::bake {

void write_png16(const std::filesystem::path& path, int width, int height, int channels,
                 const std::vector<std::uint16_t>& pixels) {
  ADF_CHECK(pixels.size() == static_cast<std::size_t>(width) * height * channels, "PNG pixel count");
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out) throw std::runtime_error("cannot create PNG writer for " + path.string());
    OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT16);
    spec.attribute("png:compressionLevel", kPngCompressionLevel);
    if (!out->open(tmp.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT16, pixels.data()) ||
        !out->close()) {
      throw std::runtime_error("cannot write " + path.string() + ": " + out->geterror());
    }
  });
}

Png16 read_png16(const std::filesystem::path& path, int channels, const std::string& kind,
                 const std::string& channel_text) {
  const std::string name = path.string();
  if (!std::filesystem::exists(path)) throw_input_error(name, "", "file does not exist");
  check_png_chunks(path);  // before libpng prints its own line for a damaged file
  auto in = OIIO::ImageInput::open(name);
  if (!in) throw_input_error(name, "", "unreadable image (" + OIIO::geterror() + ")");
  const OIIO::ImageSpec spec = in->spec();
  if (std::string(in->format_name()) != "png")
    throw_input_error(name, "", "expected a " + kind + ", got a " + in->format_name() + " file");
  if (spec.format != OIIO::TypeDesc::UINT16)
    throw_input_error(name, "", "expected a 16-bit " + kind + ", got " + std::string(spec.format.c_str()));
  if (spec.nchannels != channels && spec.nchannels != channels + 1)
    throw_input_error(name, "", "expected " + channel_text + ", got " + std::to_string(spec.nchannels));
  if (spec.width <= 0 || spec.height <= 0) throw_input_error(name, "", "image has no pixels");
  Png16 png;
  png.width = spec.width, png.height = spec.height;
  png.pixels.resize(static_cast<std::size_t>(spec.width) * spec.height * channels);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT16, png.pixels.data()))
    throw_input_error(name, "", "unreadable image (" + in->geterror() + ")");
  in->close();
  return png;
}

}  // namespace adf::bake
