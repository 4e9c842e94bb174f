#pragma once
// Images embedded in HTML: PNG encoded in memory (OpenImageIO through an IOVecOutput proxy) and
// written as a base64 data URI, so a report needs no file beside it.
#include <cstdint>
#include <string>
#include <string_view>

#include "adf/core/image.h"

namespace adf::audit {

// The PNG file bytes of an 8-bit RGB image; std::runtime_error when encoding fails.
std::string encode_png(const Image8& image);

// Standard base64 (RFC 4648, with '=' padding).
std::string base64_encode(std::string_view bytes);

// "data:image/png;base64,...".
std::string png_data_uri(const Image8& image);

// Box-downscaled by the smallest integer factor that makes it at most target_width wide
// (640 -> 320, 400 -> 200, 1242 -> 310).
Image8 thumbnail(const Image8& image, int target_width);

}  // namespace adf::audit
