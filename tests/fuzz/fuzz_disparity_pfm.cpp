// 1-channel PFM disparity (disparity/*.pfm, adf audit, adf eval --disparity).
#include "adf/bake/disparity_io.h"
#include "fuzz_flow_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return adf::fuzz::fuzz_flow_file(data, size, "disparity.pfm",
                                   [](const std::filesystem::path& p) { return adf::bake::read_disparity_pfm(p); });
}
