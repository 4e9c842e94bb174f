#include "adf/core/png_chunks.h"

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "adf/core/error.h"

namespace adf {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::uint32_t load_be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

}  // namespace

void check_png_chunks(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // the reader reports a missing or unreadable file itself
  unsigned char signature[sizeof kPngSignature] = {};
  in.read(reinterpret_cast<char*>(signature), sizeof signature);
  if (in.gcount() != static_cast<std::streamsize>(sizeof signature) ||
      std::memcmp(signature, kPngSignature, sizeof signature) != 0)
    return;  // not a PNG: read no further
  in.seekg(0, std::ios::end);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) return;  // unreadable: the reader reports it
  const std::string file = path.string();
  const std::string size = std::to_string(bytes.size());
  std::size_t pos = sizeof kPngSignature;
  while (true) {
    if (bytes.size() - pos < 12)
      throw_input_error(file, "", "truncated PNG: the file ends at byte " + size + " before its IEND chunk");
    const std::uint32_t length = load_be32(bytes.data() + pos);
    const std::string type(reinterpret_cast<const char*>(bytes.data() + pos + 4), 4);
    const std::string where = "chunk " + type + " at byte " + std::to_string(pos);
    if (length > 0x7fffffffu) throw_input_error(file, "", "corrupt PNG: " + where + " has an invalid length");
    if (bytes.size() - pos - 12 < length)
      throw_input_error(file, "",
                        "truncated PNG: " + where + " needs " + std::to_string(12 + std::size_t{length}) +
                            " bytes, the file ends at byte " + size);
    const std::uint32_t stored_crc = load_be32(bytes.data() + pos + 8 + length);
    // zlib's CRC-32 (PNG's): ~1 GB/s, a few ms for a large photo (a byte-wise table: 200 MB/s).
    if (::crc32(0L, bytes.data() + pos + 4, static_cast<uInt>(4 + std::size_t{length})) != stored_crc)
      throw_input_error(file, "", "corrupt PNG: " + where + " fails its CRC");
    if (type == "IEND") return;
    pos += 12 + std::size_t{length};
  }
}

}  // namespace adf
