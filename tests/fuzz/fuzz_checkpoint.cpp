// The model checkpoint (MODEL/model.adf, field/checkpoint_file.h) as load_model reads it. The
// input is the file without its trailing checkpoint_checksum, which the harness appends: a
// mutated input would otherwise stop at the checksum and never reach the header and blob parsers.
#include <vector>

#include "adf/field/checkpoint_file.h"
#include "adf/field/model.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto dir = adf::fuzz::fresh_scratch_dir() / "model";
  std::vector<std::uint8_t> file(data, data + size);
  const std::uint64_t checksum = adf::checkpoint_checksum(data, size);
  const auto* c = reinterpret_cast<const std::uint8_t*>(&checksum);  // little-endian, as written
  file.insert(file.end(), c, c + sizeof checksum);
  adf::fuzz::write_file(adf::field::model_checkpoint_path(dir), file.data(), file.size());
  adf::fuzz::expect_input_error_at_most([&] { (void)adf::field::load_model(dir); });
  return 0;
}
