#include "adf/app/subprocess.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

extern char** environ;

namespace adf::app {

std::optional<std::filesystem::path> find_executable(std::string_view name) {
  if (name.empty()) return std::nullopt;
  if (name.find('/') != std::string_view::npos) {
    const std::string path(name);
    if (::access(path.c_str(), X_OK) == 0) return std::filesystem::path(path);
    return std::nullopt;
  }
  const char* env = std::getenv("PATH");
  if (env == nullptr) return std::nullopt;
  const std::string_view dirs(env);
  std::size_t begin = 0;
  while (begin <= dirs.size()) {
    std::size_t end = dirs.find(':', begin);
    if (end == std::string_view::npos) end = dirs.size();
    const std::string_view dir = dirs.substr(begin, end - begin);
    if (!dir.empty()) {  // an empty entry would mean the current folder: not searched
      const std::filesystem::path candidate = std::filesystem::path(dir) / name;
      std::error_code ec;
      if (std::filesystem::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
    begin = end + 1;
  }
  return std::nullopt;
}

std::filesystem::path self_executable() { return std::filesystem::read_symlink("/proc/self/exe"); }

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log_file) {
  if (argv.empty()) throw std::runtime_error("ChildProcess: empty argument vector");
  if (log_file.has_parent_path()) std::filesystem::create_directories(log_file.parent_path());
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  const int rc = ::posix_spawn(&pid_, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !done_) {
    terminate();
    wait();
  }
}

bool ChildProcess::poll() {
  if (done_) return true;
  const pid_t r = ::waitpid(pid_, &wait_status_, WNOHANG);
  if (r == pid_) done_ = true;
  if (r < 0 && errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  return done_;
}

void ChildProcess::wait() {
  while (!done_) {
    const pid_t r = ::waitpid(pid_, &wait_status_, 0);
    if (r == pid_) done_ = true;
    if (r < 0 && errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
}

void ChildProcess::terminate() {
  if (pid_ > 0 && !done_) ::kill(pid_, SIGTERM);
}

bool ChildProcess::succeeded() const { return done_ && WIFEXITED(wait_status_) && WEXITSTATUS(wait_status_) == 0; }

std::string ChildProcess::status() const {
  if (!done_) return "running";
  if (WIFEXITED(wait_status_)) return "exit status " + std::to_string(WEXITSTATUS(wait_status_));
  if (WIFSIGNALED(wait_status_)) {
    const int sig = WTERMSIG(wait_status_);
    const char* name = ::strsignal(sig);
    return "killed by signal " + std::to_string(sig) + (name != nullptr ? std::string(" (") + name + ")" : "");
  }
  return "wait status " + std::to_string(wait_status_);
}

std::string last_matching_line(const std::filesystem::path& file, std::string_view prefix) {
  std::ifstream in(file);
  std::string line, matched, last;
  while (std::getline(in, line)) {
    // A progress line on a terminal may hold carriage returns: keep the text after the last.
    const std::size_t cr = line.find_last_of('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (line.empty()) continue;
    last = line;
    if (!prefix.empty() && line.starts_with(prefix)) matched = line;
  }
  return matched.empty() ? last : matched;
}

}  // namespace adf::app
