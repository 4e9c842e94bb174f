#include "fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace adf::fuzz {

namespace fs = std::filesystem;

fs::path fresh_scratch_dir() {
  static const fs::path root = [] {
    const char* tmpdir = std::getenv("TMPDIR");
    const fs::path base = tmpdir != nullptr ? fs::path(tmpdir) : fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    return base / ("adf-fuzz-" + std::to_string(::getpid()));
  }();
  std::error_code ec;
  fs::remove_all(root, ec);
  fs::create_directories(root);
  return root;
}

void write_file(const fs::path& path, const std::uint8_t* data, std::size_t size) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) report_finding(("the harness cannot write " + path.string()).c_str());
}

std::vector<std::string_view> split_parts(const std::uint8_t* data, std::size_t size, int parts) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (static_cast<int>(out.size()) + 1 < parts) {
    const std::size_t at = all.find(kPartSeparator, start);
    if (at == std::string_view::npos) break;
    out.push_back(all.substr(start, at - start));
    start = at + kPartSeparator.size();
  }
  out.push_back(all.substr(std::min(start, all.size())));
  out.resize(static_cast<std::size_t>(parts));
  return out;
}

void report_finding(const char* what) {
  std::fprintf(stderr, "adf fuzz finding: a reader threw something other than adf::InputError: %s\n", what);
  std::abort();
}

}  // namespace adf::fuzz
