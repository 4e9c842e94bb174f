// Middlebury .flo flow.
#include "fuzz_flow_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return adf::fuzz::fuzz_flow_file(data, size, "flow.flo",
                                   [](const std::filesystem::path& p) { return adf::bake::read_flow_flo(p); });
}
