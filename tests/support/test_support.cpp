#include "support/test_support.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include "adf/core/atomic_file.h"

namespace adf::test {

std::filesystem::path temp_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string leaf = name;
  if (info) leaf = std::string(info->test_suite_name()) + "." + info->name() + "." + name;
  // ctest runs every test in its own process, several at once: the pid keeps suite-level
  // fixtures (created outside any test, with no test name) of concurrent processes apart.
  leaf += '.';
  leaf += std::to_string(::getpid());
  for (char& c : leaf)
    if (c == '/') c = '_';
  const std::filesystem::path dir = std::filesystem::path(ADF_BINARY_DIR) / "test-tmp" / leaf;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::optional<std::filesystem::path> shared_data(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(ADF_SOURCE_DIR) / ".." / "shared" / "data" / name;
  if (std::filesystem::exists(p)) return std::filesystem::canonical(p);
  return std::nullopt;
}

std::map<std::string, std::string> read_tree(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[std::filesystem::relative(e.path(), root).string()] = read_text_file(e.path());
  return files;
}

}  // namespace adf::test
