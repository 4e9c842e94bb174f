#pragma once
// A PNG file's chunk structure, checked before the file is decoded. For a damaged PNG libpng
// prints its own "libpng error: ..." line to stderr before adf's error: OpenImageIO's error
// handler returns to libpng, whose default handler then prints and unwinds, and nothing outside
// OpenImageIO can replace it. A truncated or corrupted file is caught here first, as one
// InputError line, so that libpng never sees it.
#include <filesystem>

namespace adf {

// Throws InputError naming `path` when the file starts with the PNG signature and a chunk is
// cut short, fails its CRC, or no IEND chunk ends it. Files that are not PNGs pass untouched.
void check_png_chunks(const std::filesystem::path& path);

}  // namespace adf
