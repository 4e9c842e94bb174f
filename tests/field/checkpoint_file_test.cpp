#include "adf/field/checkpoint_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "support/test_support.h"

namespace adf {
namespace {

CheckpointFile sample_file() {
  CheckpointFile f;
  f.header_json = R"({"config": {"levels": 16}})";
  std::vector<float> params(1000);
  for (size_t i = 0; i < params.size(); ++i) params[i] = 0.25f * static_cast<float>(i);
  f.add_vector("params", params);
  f.add_vector("bits", std::vector<std::uint8_t>{1, 2, 3});
  return f;
}

std::string error_of(const std::filesystem::path& p) {
  try {
    read_checkpoint_file(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CheckpointFile, RoundTrip) {
  const auto dir = test::temp_dir("ckpt");
  write_checkpoint_file(dir / "m.adf", sample_file());
  const CheckpointFile back = read_checkpoint_file(dir / "m.adf");
  EXPECT_EQ(back.header_json, sample_file().header_json);
  std::vector<float> params;
  back.get_vector(dir / "m.adf", "params", params, 1000);
  EXPECT_EQ(params[999], 0.25f * 999.0f);
  EXPECT_THROW(back.get_vector(dir / "m.adf", "params", params, 999), InputError);
  EXPECT_THROW(back.get_vector(dir / "m.adf", "missing", params), InputError);
}

TEST(CheckpointFile, WrongTruncatedOrCorruptFilesAreClearErrors) {
  const auto dir = test::temp_dir("bad");
  EXPECT_NE(error_of(dir / "absent.adf").find("does not exist"), std::string::npos);
  std::ofstream(dir / "foreign.adf") << "PK\x03\x04 this is a zip file";
  EXPECT_NE(error_of(dir / "foreign.adf").find("not an adf checkpoint"), std::string::npos);

  write_checkpoint_file(dir / "m.adf", sample_file());
  const std::string bytes = read_text_file(dir / "m.adf");
  for (size_t cut : {size_t{10}, bytes.size() / 2, bytes.size() - 1}) {
    std::ofstream(dir / "cut.adf", std::ios::binary) << bytes.substr(0, cut);
    EXPECT_NE(error_of(dir / "cut.adf").find("truncated"), std::string::npos) << cut;
  }
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  std::ofstream(dir / "flip.adf", std::ios::binary) << flipped;
  EXPECT_NE(error_of(dir / "flip.adf").find("corrupt"), std::string::npos);

  std::string other_version = bytes;
  other_version[8] = 99;  // the u32 version follows the 8-byte magic
  std::ofstream(dir / "v99.adf", std::ios::binary) << other_version;
  EXPECT_NE(error_of(dir / "v99.adf").find("version 99"), std::string::npos);
}

}  // namespace
}  // namespace adf
