#include "adf/core/png_chunks.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "adf/core/error.h"

namespace adf {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

// CRC-32 of PNG chunks (ISO 3309, polynomial 0xedb88320), table-driven.
std::uint32_t crc32(const unsigned char* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xffu] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

std::uint32_t load_be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

}  // namespace

void check_png_chunks(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // the reader reports a missing or unreadable file itself
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof kPngSignature ||
      std::memcmp(bytes.data(), kPngSignature, sizeof kPngSignature) != 0)
    return;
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
    if (crc32(bytes.data() + pos + 4, 4 + std::size_t{length}) != stored_crc)
      throw_input_error(file, "", "corrupt PNG: " + where + " fails its CRC");
    if (type == "IEND") return;
    pos += 12 + std::size_t{length};
  }
}

}  // namespace adf
