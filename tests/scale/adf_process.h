#pragma once
// Running the built `adf` binary from a test: arguments as a vector (no shell), stdout and
// stderr captured together, optionally with PATH replaced.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "support/child_process.h"
#include "support/test_support.h"

extern char** environ;

namespace adf::test {

using AdfResult = ProcessResult;

// Runs ADF_BINARY_DIR/adf with `args` and the test's environment; `path_env` replaces PATH when given.
inline AdfResult run_adf(const std::vector<std::string>& args, const std::filesystem::path& log,
                         const std::optional<std::string>& path_env = std::nullopt) {
  std::vector<std::string> argv = {std::string(ADF_BINARY_DIR) + "/adf"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    if (!(path_env && entry.starts_with("PATH="))) env.push_back(entry);
  }
  if (path_env) env.push_back("PATH=" + *path_env);
  return run_process(std::move(argv), std::move(env), log);
}

}  // namespace adf::test
