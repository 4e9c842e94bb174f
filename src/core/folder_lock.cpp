#include "adf/core/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>

#include "adf/core/error.h"

namespace adf {
namespace fs = std::filesystem;

namespace {

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// "adf bake (pid 4242 on node17, since ...)" from the holder's lock file; "another process" when
// it has not written it yet.
std::string describe_holder(int fd) {
  std::string text(4096, '\0');
  const ssize_t n = ::pread(fd, text.data(), text.size(), 0);
  if (n <= 0) return "another process";
  text.resize(static_cast<size_t>(n));
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return "another process";
  return j.value("command", std::string("adf")) + " (pid " + std::to_string(j.value("pid", 0)) + " on " +
         j.value("host", std::string("?")) + ", since " + j.value("since", std::string("?")) + ")";
}

void write_holder(int fd, const std::string& command) {
  const std::string text = nlohmann::json{{"command", command},
                                          {"pid", static_cast<long long>(::getpid())},
                                          {"host", host_name()},
                                          {"since", utc_now()}}
                               .dump() +
                           "\n";
  // Best effort: the lock is the flock, the text only names its holder.
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t written = ::pwrite(fd, text.data(), text.size(), 0);
  }
}

bool same_file(int fd, const fs::path& path) {
  struct stat by_fd {}, by_path {};
  return ::fstat(fd, &by_fd) == 0 && ::stat(path.c_str(), &by_path) == 0 && by_fd.st_dev == by_path.st_dev &&
         by_fd.st_ino == by_path.st_ino;
}

}  // namespace

fs::path FolderLock::lock_path(const fs::path& folder) { return folder / ".adf.lock"; }

FolderLock::FolderLock(const fs::path& folder, const std::string& command) : path_(lock_path(folder)) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw_input_error(folder.string(), "output folder", "cannot create it: " + ec.message());
  // A releasing holder removes the file: a lock taken on the file it removed is no lock, so the
  // path is opened again until the locked file is the one the path names.
  for (int attempt = 0; attempt < 16; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw_input_error(path_.string(), "lock", std::string("cannot create it: ") + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string holder = describe_holder(fd);
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw_input_error(path_.string(), "lock",
                          "in use by " + holder + ": one process writes a folder at a time (wait for it, or choose another --out)");
      throw_input_error(path_.string(), "lock", std::string("cannot lock it: ") + std::strerror(err));
    }
    if (same_file(fd, path_)) {
      fd_ = fd;
      write_holder(fd_, command);
      return;
    }
    ::close(fd);
  }
  throw_input_error(path_.string(), "lock", "the lock file keeps being replaced by other processes");
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still holding it (see the constructor)
  ::close(fd_);
}

}  // namespace adf
