// COLMAP binary model (cameras.bin, images.bin, points3D.bin).
#include "fuzz_colmap.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return adf::fuzz::fuzz_colmap_model(data, size, ".bin");
}
