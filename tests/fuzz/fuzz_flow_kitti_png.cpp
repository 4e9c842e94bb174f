// KITTI 16-bit PNG flow (flow_occ/*.png).
#include "fuzz_flow_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return adf::fuzz::fuzz_flow_file(data, size, "flow.png",
                                   [](const std::filesystem::path& p) { return adf::bake::read_flow_kitti_png(p); });
}
