#pragma once
// A COLMAP model in one input: cameras, images and points3D cut by kPartSeparator.
#include <array>
#include <string>

#include "adf/core/colmap.h"
#include "fuzz_support.h"

namespace adf::fuzz {

inline int fuzz_colmap_model(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  const std::filesystem::path dir = fresh_scratch_dir() / "sparse";
  const std::vector<std::string_view> parts = split_parts(data, size, 3);
  const std::array<const char*, 3> names = {"cameras", "images", "points3D"};
  for (std::size_t k = 0; k < names.size(); ++k)
    write_file(dir / (std::string(names[k]) + extension), reinterpret_cast<const std::uint8_t*>(parts[k].data()),
               parts[k].size());
  expect_input_error_at_most([&] { (void)read_colmap_model(dir, dir / "images", MissingImages::Ignore); });
  return 0;
}

}  // namespace adf::fuzz
