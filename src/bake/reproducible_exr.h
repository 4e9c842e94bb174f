#pragma once
// Private to the bake stage: float32 EXR writing with a fixed DateTime, because OpenImageIO
// stamps the current time (capDate) otherwise and the dataset must be byte-reproducible.
#include <filesystem>

#include "adf/core/image.h"

namespace adf::bake {

void write_exr_reproducible(const std::filesystem::path& path, const ImageF& image);

}  // namespace adf::bake
