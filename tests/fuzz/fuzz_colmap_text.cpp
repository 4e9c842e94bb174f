// COLMAP text model (cameras.txt, images.txt, points3D.txt).
#include "fuzz_colmap.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return adf::fuzz::fuzz_colmap_model(data, size, ".txt");
}
