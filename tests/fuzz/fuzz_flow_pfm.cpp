// PFM: as flow ('PF') and as a plain image ('PF' or 'Pf').
#include "fuzz_flow_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  adf::fuzz::fuzz_flow_file(data, size, "flow.pfm",
                            [](const std::filesystem::path& p) { return adf::bake::read_flow_pfm(p); });
  return adf::fuzz::fuzz_flow_file(data, size, "image.pfm",
                                   [](const std::filesystem::path& p) { return adf::bake::read_pfm(p); });
}
