// transforms.json (instant-ngp / nerfstudio): the input is the file; images need not exist.
#include "adf/core/transforms_json.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = adf::fuzz::fresh_scratch_dir() / "transforms.json";
  adf::fuzz::write_file(path, data, size);
  adf::fuzz::expect_input_error_at_most([&] { (void)adf::read_transforms_json(path, adf::MissingImages::Ignore); });
  return 0;
}
