#pragma once
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "adf/core/error.h"

namespace adf::test {

// A fresh empty directory under the build tree (build/test-tmp), unique per test and process.
std::filesystem::path temp_dir(const std::string& name);

// ../shared/data/<name> relative to the source tree, when present (optional tests skip otherwise).
std::optional<std::filesystem::path> shared_data(const std::string& name);

// Every regular file under root (a baked dataset), its bytes by its path relative to root.
std::map<std::string, std::string> read_tree(const std::filesystem::path& root);

// read(path) throws an InputError whose message names the file and contains `needle`.
template <typename F>
void expect_input_error_naming(const std::filesystem::path& path, F&& read, const std::string& needle) {
  try {
    read(path);
    FAIL() << "no InputError for " << path;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

}  // namespace adf::test

// Skips the current test with a message when ../shared is absent.
#define ADF_REQUIRE_SHARED(var, name)                                                   \
  auto var##_opt = ::adf::test::shared_data(name);                                      \
  if (!var##_opt) GTEST_SKIP() << "../shared/data/" << (name) << " is absent: skipped"; \
  const std::filesystem::path var = *var##_opt
