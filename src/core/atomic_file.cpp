#include "adf/core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>

#include "adf/core/error.h"

namespace adf {

void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp_path)>& write) {
  static std::atomic<unsigned> counter{0};
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  const std::string stem = path.stem().string();
  const std::filesystem::path tmp =
      path.parent_path() / (stem + ".tmp-" + std::to_string(::getpid()) + "-" +
                            std::to_string(counter.fetch_add(1)) + path.extension().string());
  try {
    write(tmp);
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

void write_text_atomically(const std::filesystem::path& path, const std::string& text) {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path.string());
  });
}

namespace {

// The whole file in one read into a buffer of its size (no stream-buffer growth and copies).
template <typename Buffer>
Buffer read_whole_file(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw_input_error(path.string(), "", "file does not exist");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw_input_error(path.string(), "", "cannot open file for reading");
  const std::streamoff size = in.tellg();
  if (size < 0) throw_input_error(path.string(), "", "cannot tell the file's size");
  Buffer buf(static_cast<size_t>(size), typename Buffer::value_type{});
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(buf.data()), size))
    throw_input_error(path.string(), "", "cannot read the file (" + std::to_string(size) + " bytes expected)");
  return buf;
}

}  // namespace

std::string read_text_file(const std::filesystem::path& path) { return read_whole_file<std::string>(path); }

std::vector<std::uint8_t> read_binary_file(const std::filesystem::path& path) {
  return read_whole_file<std::vector<std::uint8_t>>(path);
}

}  // namespace adf
