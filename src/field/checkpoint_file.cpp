#include "adf/field/checkpoint_file.h"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"

namespace adf {
namespace {

constexpr char kMagic[8] = {'A', 'D', 'F', 'M', 'O', 'D', 'E', 'L'};


class Writer {
 public:
  template <typename T>
  void pod(const T& v) { raw(&v, sizeof(T)); }
  void raw(const void* p, size_t n) {
    if (n == 0) return;
    const size_t at = buf.size();
    buf.resize(at + n);
    std::memcpy(buf.data() + at, p, n);
  }
  std::vector<std::uint8_t> buf;
};

class Reader {
 public:
  Reader(const std::vector<std::uint8_t>& b, std::string file) : buf_(b), file_(std::move(file)) {}
  template <typename T>
  T pod(const char* what) {
    T v;
    raw(&v, sizeof(T), what);
    return v;
  }
  void raw(void* p, size_t n, const char* what) {
    if (n > buf_.size() - pos_)
      throw_input_error(file_, what, "file is truncated (expected " + std::to_string(n) + " more bytes)");
    if (n == 0) return;  // p may be an empty vector's null data()
    std::memcpy(p, buf_.data() + pos_, n);
    pos_ += n;
  }
  size_t pos() const { return pos_; }

 private:
  const std::vector<std::uint8_t>& buf_;
  std::string file_;
  size_t pos_ = 0;
};

}  // namespace

std::uint64_t checkpoint_checksum(const std::uint8_t* data, size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 1099511628211ULL;
  }
  return h;
}

void CheckpointFile::add(const std::string& name, const void* data, size_t bytes) {
  CheckpointBlob b;
  b.name = name;
  b.bytes.resize(bytes);
  if (bytes) std::memcpy(b.bytes.data(), data, bytes);
  blobs.push_back(std::move(b));
}

const CheckpointBlob* CheckpointFile::find(const std::string& name) const {
  for (const auto& b : blobs)
    if (b.name == name) return &b;
  return nullptr;
}

const CheckpointBlob& CheckpointFile::require(const std::string& file, const std::string& name, size_t elem,
                                              std::int64_t expected_count) const {
  const CheckpointBlob* b = find(name);
  if (!b) throw_input_error(file, name, "missing from the checkpoint");
  if (b->bytes.size() % elem != 0 ||
      (expected_count >= 0 && b->bytes.size() != static_cast<size_t>(expected_count) * elem)) {
    throw_input_error(file, name,
                      "expected " + (expected_count >= 0 ? std::to_string(expected_count * static_cast<std::int64_t>(elem))
                                                         : "a multiple of " + std::to_string(elem)) +
                          " bytes, got " + std::to_string(b->bytes.size()));
  }
  return *b;
}

void write_checkpoint_file(const std::filesystem::path& path, const CheckpointFile& file) {
  Writer w;
  w.raw(kMagic, sizeof kMagic);
  w.pod(kCheckpointVersion);
  w.pod(static_cast<std::uint64_t>(file.header_json.size()));
  w.raw(file.header_json.data(), file.header_json.size());
  w.pod(static_cast<std::uint32_t>(file.blobs.size()));
  for (const auto& b : file.blobs) {
    w.pod(static_cast<std::uint32_t>(b.name.size()));
    w.raw(b.name.data(), b.name.size());
    w.pod(static_cast<std::uint64_t>(b.bytes.size()));
    w.raw(b.bytes.data(), b.bytes.size());
  }
  w.pod(checkpoint_checksum(w.buf.data(), w.buf.size()));
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(w.buf.data()), static_cast<std::streamsize>(w.buf.size()));
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path.string());
  });
}

CheckpointFile read_checkpoint_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  if (!std::filesystem::exists(path)) throw_input_error(name, "", "checkpoint does not exist");
  const std::vector<std::uint8_t> buf = read_binary_file(path);
  Reader r(buf, name);
  char magic[8] = {};
  if (buf.size() < sizeof magic || (r.raw(magic, sizeof magic, "magic"), std::memcmp(magic, kMagic, 8) != 0))
    throw_input_error(name, "magic", "not an adf checkpoint (expected it to start with ADFMODEL)");
  const auto version = r.pod<std::uint32_t>("version");
  if (version != kCheckpointVersion)
    throw_input_error(name, "version",
                      "checkpoint format version " + std::to_string(version) + ", this adf reads version " +
                          std::to_string(kCheckpointVersion) + " (retrain the model or use a matching adf)");
  CheckpointFile file;
  const auto header_bytes = r.pod<std::uint64_t>("header");
  if (header_bytes > buf.size()) throw_input_error(name, "header", "file is truncated");
  file.header_json.resize(header_bytes);
  r.raw(file.header_json.data(), header_bytes, "header");
  const auto count = r.pod<std::uint32_t>("blob count");
  for (std::uint32_t i = 0; i < count; ++i) {
    CheckpointBlob b;
    const auto nb = r.pod<std::uint32_t>("blob name");
    if (nb > 4096) throw_input_error(name, "blob " + std::to_string(i), "corrupt blob name length");
    b.name.resize(nb);
    r.raw(b.name.data(), nb, "blob name");
    const auto size = r.pod<std::uint64_t>(b.name.c_str());
    if (size > buf.size()) throw_input_error(name, b.name, "file is truncated");
    b.bytes.resize(size);
    r.raw(b.bytes.data(), size, b.name.c_str());
    file.blobs.push_back(std::move(b));
  }
  const size_t body = r.pos();
  const auto checksum = r.pod<std::uint64_t>("checksum");
  if (checksum != checkpoint_checksum(buf.data(), body)) throw_input_error(name, "checksum", "checkpoint is corrupt");
  return file;
}

}  // namespace adf
