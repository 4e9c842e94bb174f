#pragma once
// A flow file written from the input and read back by one of bake/flow_io.h's readers.
#include <string>

#include "adf/bake/flow_io.h"
#include "fuzz_support.h"

namespace adf::fuzz {

template <typename Read>
int fuzz_flow_file(const std::uint8_t* data, std::size_t size, const std::string& name, Read read) {
  const std::filesystem::path path = fresh_scratch_dir() / name;
  write_file(path, data, size);
  expect_input_error_at_most([&] { (void)read(path); });
  return 0;
}

}  // namespace adf::fuzz
