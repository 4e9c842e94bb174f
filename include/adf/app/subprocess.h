#pragma once
// Child processes without a shell: posix_spawn with an argument vector (user paths are never
// parsed by a shell), stdout and stderr appended to a log file. Used to run COLMAP (`adf pose`)
// and one `adf run` per scene (`adf batch`).
#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace adf::app {

// The first executable file `name` in the directories of $PATH (an empty or unset PATH finds
// nothing). A name holding a '/' is returned as is when it is executable.
std::optional<std::filesystem::path> find_executable(std::string_view name);

// The running binary (/proc/self/exe resolved), so children run the same build.
std::filesystem::path self_executable();

class ChildProcess {
 public:
  // Starts argv[0] (an executable path, not searched on PATH) with argv. stdout and stderr are
  // appended to log_file (created when missing); stdin is /dev/null. Throws std::runtime_error
  // when the process cannot be started.
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log_file);
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();  // a child still running is terminated (SIGTERM) and reaped

  // True once the child has exited (then status() is valid). Does not block.
  bool poll();
  void wait();  // blocks until the child has exited
  void terminate();  // SIGTERM; wait() afterwards

  bool succeeded() const;     // exited with status 0
  std::string status() const;  // "exit status 1", "killed by signal 9 (Killed)"
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  int wait_status_ = 0;
};

// The last line of a text file starting with `prefix` (e.g. "adf: error:"), or its last
// non-empty line when none does; empty when the file is missing or empty.
std::string last_matching_line(const std::filesystem::path& file, std::string_view prefix);

}  // namespace adf::app
