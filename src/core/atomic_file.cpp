#include "adf/core/atomic_file.h"

#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "adf/core/error.h"

namespace adf {

namespace {

// Below this much free space, a failed write is taken to be a full disk: a writer that fails
// on a disk this full would not succeed on it for any other reason.
constexpr std::uintmax_t kFullDiskBytes = 64 * 1024;

// After a failed write into `dir`: the system's cause (an errno value), or 0 when the system
// reports none (the writer's own failure). Libraries (OpenEXR, OpenImageIO) replace the cause
// by their own message, so the errno they leave is only one witness; the file system's state
// (full, read-only, not writable) is the other. Called while the partial temporary still exists,
// so that the space it took still counts as used.
int write_failure_cause(const std::filesystem::path& dir, int errno_at_failure) {
  switch (errno_at_failure) {
    case ENOSPC:
    case EDQUOT:
    case EROFS:
    case EACCES:
    case EPERM:
    case EIO:
    case EFBIG:
      return errno_at_failure;
    default:
      break;
  }
  const std::string folder = dir.empty() ? std::string(".") : dir.string();
  struct statvfs fs {};
  if (::statvfs(folder.c_str(), &fs) == 0) {
    if ((fs.f_flag & ST_RDONLY) != 0) return EROFS;
    if (static_cast<std::uintmax_t>(fs.f_bavail) * fs.f_frsize < kFullDiskBytes) return ENOSPC;
  }
  if (::access(folder.c_str(), W_OK) != 0) return errno;
  return 0;
}

}  // namespace

void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp_path)>& write) {
  static std::atomic<unsigned> counter{0};
  if (path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) throw_system_error(path.parent_path().string(), "cannot create the folder", ec.value());
  }
  const std::string stem = path.stem().string();
  const std::filesystem::path tmp =
      path.parent_path() / (stem + ".tmp-" + std::to_string(::getpid()) + "-" +
                            std::to_string(counter.fetch_add(1)) + path.extension().string());
  std::error_code ignored;
  errno = 0;  // what the writer leaves here is the witness of its failure (write_failure_cause)
  try {
    write(tmp);
  } catch (const SystemError&) {
    std::filesystem::remove(tmp, ignored);
    throw;
  } catch (...) {
    const int cause = write_failure_cause(path.parent_path(), errno);
    std::filesystem::remove(tmp, ignored);
    if (cause != 0) throw_system_error(path.string(), "cannot write", cause);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ignored);
    throw_system_error(path.string(), "cannot rename " + tmp.filename().string() + " to it", ec.value());
  }
}

void write_text_atomically(const std::filesystem::path& path, const std::string& text) {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
  });
}

namespace {

// The whole file in one read into a buffer of its size (no stream-buffer growth and copies).
template <typename Buffer>
Buffer read_whole_file(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw_input_error(path.string(), "", "file does not exist");
  errno = 0;
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
    throw_input_error(path.string(), "",
                      std::string("cannot open file for reading") + (errno != 0 ? std::string(" (") + std::strerror(errno) + ")" : ""));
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
