#pragma once
// Running the built `adf` binary from a test: arguments as a vector (no shell), stdout and
// stderr captured together, optionally with PATH replaced.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

extern char** environ;

namespace adf::test {

struct AdfResult {
  int exit_code = -1;  // -1: killed by a signal or not started
  std::string output;  // stdout and stderr
};

inline std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs ADF_BINARY_DIR/adf with `args`; `path_env` replaces PATH when given.
inline AdfResult run_adf(const std::vector<std::string>& args, const std::filesystem::path& log,
                         const std::optional<std::string>& path_env = std::nullopt) {
  std::vector<std::string> argv = {std::string(ADF_BINARY_DIR) + "/adf"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (std::string& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    if (!(path_env && entry.starts_with("PATH="))) env.push_back(entry);
  }
  if (path_env) env.push_back("PATH=" + *path_env);
  std::vector<char*> cenv;
  for (std::string& e : env) cenv.push_back(e.data());
  cenv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  AdfResult result;
  const int rc = ::posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, cargv.data(), cenv.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return result;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  result.output = file_text(log);
  return result;
}

}  // namespace adf::test
