#pragma once
// Outputs appear complete or not at all: write under a temporary name in the same directory,
// then rename over the final name (atomic on POSIX file systems).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace adf {

// Calls write(tmp_path), then renames tmp_path to `path`. The temporary keeps the final
// extension (name.tmp-<pid>.ext) so that extension-driven writers (OpenImageIO) pick the
// right format. On an exception the temporary is removed and the exception rethrown.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp_path)>& write);

void write_text_atomically(const std::filesystem::path& path, const std::string& text);

// The whole file; InputError naming it if it is missing or unreadable.
std::string read_text_file(const std::filesystem::path& path);
std::vector<std::uint8_t> read_binary_file(const std::filesystem::path& path);

}  // namespace adf
