#include "reproducible_exr.h"

#include <OpenImageIO/imageio.h>

#include <stdexcept>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"

namespace adf::bake {

void write_exr_reproducible(const std::filesystem::path& path, const ImageF& image) {
  ADF_CHECK(image.data.size() == static_cast<size_t>(image.width) * image.height * image.channels, "image size");
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out) throw std::runtime_error("cannot create EXR writer for " + path.string());
    OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT);
    if (static_cast<int>(image.channel_names.size()) == image.channels) spec.channelnames = image.channel_names;
    spec.attribute("compression", "zip");
    spec.attribute("DateTime", "1970:01:01 00:00:00");
    if (!out->open(tmp.string(), spec) || !out->write_image(OIIO::TypeDesc::FLOAT, image.data.data()) ||
        !out->close())
      throw std::runtime_error("cannot write " + path.string() + ": " + out->geterror());
  });
}

}  // namespace adf::bake
