#pragma once
// The versioned checkpoint container: magic, format version, a JSON header, named binary blobs
// and a checksum, so that a wrong, foreign or truncated file is a clear error, never garbage.
//
// Layout (little-endian):
//   "ADFMODEL" (8 bytes) | u32 version | u64 header_bytes | header (UTF-8 JSON) |
//   u32 blob_count | per blob: u32 name_bytes, name, u64 size, bytes | u64 FNV-1a of all before.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace adf {

inline constexpr std::uint32_t kCheckpointVersion = 1;

struct CheckpointBlob {
  std::string name;
  std::vector<std::uint8_t> bytes;
};

struct CheckpointFile {
  std::string header_json;
  std::vector<CheckpointBlob> blobs;

  void add(const std::string& name, const void* data, size_t bytes);
  template <typename T>
  void add_vector(const std::string& name, const std::vector<T>& v) {
    add(name, v.data(), v.size() * sizeof(T));
  }
  const CheckpointBlob* find(const std::string& name) const;
  // Copies blob `name` into v, checking its size is a multiple of sizeof(T) (and equals
  // expected_count when that is >= 0). Throws InputError naming `file` otherwise.
  template <typename T>
  void get_vector(const std::string& file, const std::string& name, std::vector<T>& v,
                  std::int64_t expected_count = -1) const {
    const CheckpointBlob& b = require(file, name, sizeof(T), expected_count);
    v.resize(b.bytes.size() / sizeof(T));
    if (!v.empty()) std::copy_n(b.bytes.data(), b.bytes.size(), reinterpret_cast<std::uint8_t*>(v.data()));
  }
  // Copies blob `name` into out, which it must fill exactly; throws InputError naming `file` otherwise.
  template <typename T>
  void get_into(const std::string& file, const std::string& name, std::span<T> out) const {
    const CheckpointBlob& b = require(file, name, sizeof(T), static_cast<std::int64_t>(out.size()));
    if (!out.empty()) std::copy_n(b.bytes.data(), b.bytes.size(), reinterpret_cast<std::uint8_t*>(out.data()));
  }

 private:
  const CheckpointBlob& require(const std::string& file, const std::string& name, size_t elem,
                                std::int64_t expected_count) const;
};

// The trailing checksum: FNV-1a (64-bit) of every byte before it.
std::uint64_t checkpoint_checksum(const std::uint8_t* data, size_t n);

void write_checkpoint_file(const std::filesystem::path& path, const CheckpointFile& file);
// Throws InputError when the file is missing, not a checkpoint, of another version, truncated
// or corrupt.
CheckpointFile read_checkpoint_file(const std::filesystem::path& path);

}  // namespace adf
