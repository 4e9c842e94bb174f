#pragma once
#include <filesystem>
#include <optional>
#include <string>

namespace adf::test {

// A fresh empty directory under the build tree (build/test-tmp), unique per test and process.
std::filesystem::path temp_dir(const std::string& name);

// ../shared/data/<name> relative to the source tree, when present (optional tests skip otherwise).
std::optional<std::filesystem::path> shared_data(const std::string& name);

}  // namespace adf::test

// Skips the current test with a message when ../shared is absent.
#define ADF_REQUIRE_SHARED(var, name)                                                   \
  auto var##_opt = ::adf::test::shared_data(name);                                      \
  if (!var##_opt) GTEST_SKIP() << "../shared/data/" << (name) << " is absent: skipped"; \
  const std::filesystem::path var = *var##_opt
