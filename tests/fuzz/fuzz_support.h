#pragma once
// What every fuzz target shares (docs/fuzzing.md): a private scratch folder, the input written
// to a file there, and the contract checked on every input: a reader of user input either
// succeeds or throws adf::InputError (a one-line message naming the file). Any other exception
// is a finding: it is printed and the process aborts, so that libFuzzer keeps the input.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace adf::fuzz {

// A folder of this process's own, emptied on each call (TMPDIR, /dev/shm when it exists).
std::filesystem::path fresh_scratch_dir();

// Writes bytes to path (creating its folder).
void write_file(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size);

// The input cut at each kPartSeparator into up to `parts` pieces (the last takes the rest);
// missing pieces are empty. Lets one input hold several files (a COLMAP model).
inline constexpr std::string_view kPartSeparator = "\n--8<--\n";
std::vector<std::string_view> split_parts(const std::uint8_t* data, std::size_t size, int parts);

// Runs read(); returns normally when it succeeds or throws InputError, aborts otherwise.
template <typename Read>
void expect_input_error_at_most(Read&& read);

[[noreturn]] void report_finding(const char* what);

}  // namespace adf::fuzz

#include "adf/core/error.h"

template <typename Read>
void adf::fuzz::expect_input_error_at_most(Read&& read) {
  try {
    read();
  } catch (const adf::InputError&) {
  } catch (const std::exception& e) {
    report_finding(e.what());
  }
}
