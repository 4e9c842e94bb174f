// Damaged PNGs: one InputError line naming the file, and nothing from libpng on stderr.
#include "adf/core/png_chunks.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <vector>

#include "adf/core/error.h"
#include "adf/core/image.h"
#include "support/test_support.h"

namespace adf {
namespace {

namespace fs = std::filesystem;

std::vector<char> read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const fs::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A PNG of noise (xorshift32), which does not compress: its IDAT chunk is nearly the whole file.
fs::path noisy_png(const fs::path& dir) {
  Image8 img(64, 48);
  std::uint32_t state = 2463534242u;
  for (std::uint8_t& v : img.rgb) {
    state ^= state << 13, state ^= state >> 17, state ^= state << 5;
    v = static_cast<std::uint8_t>(state >> 24);
  }
  write_png(dir / "good.png", img);
  return dir / "good.png";
}

// The InputError `read` throws, with what it printed to stderr meanwhile.
std::pair<std::string, std::string> error_and_stderr(const std::function<void()>& read) {
  std::string error = "no InputError";
  testing::internal::CaptureStderr();  // fd 2, so libpng's fprintf(stderr) would be caught too
  try {
    read();
  } catch (const InputError& e) {
    error = e.what();
  }
  return {error, testing::internal::GetCapturedStderr()};
}

TEST(PngChunks, TruncatedPngIsOneLineNamingTheFileWithNothingFromLibpng) {
  const auto dir = test::temp_dir("png_truncated");
  std::vector<char> bytes = read_all(noisy_png(dir));
  ASSERT_GT(bytes.size(), 64u * 48u * 3u);  // noise: no smaller than its pixels
  bytes.resize(2000);
  const fs::path bad = dir / "bad.png";
  write_all(bad, bytes);
  for (const auto& read :
       std::vector<std::function<void()>>{[&] { read_image_rgb8(bad); }, [&] { read_image_float(bad); }}) {
    const auto [error, err] = error_and_stderr(read);
    EXPECT_EQ(error.rfind(bad.string() + ": truncated PNG: chunk IDAT at byte ", 0), 0u) << error;
    EXPECT_NE(error.find("the file ends at byte 2000"), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    EXPECT_EQ(err, "");
  }
}

TEST(PngChunks, FlippedByteFailsTheChunkCrc) {
  const auto dir = test::temp_dir("png_crc");
  std::vector<char> bytes = read_all(noisy_png(dir));
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x40);
  const fs::path bad = dir / "bad.png";
  write_all(bad, bytes);
  const auto [error, err] = error_and_stderr([&] { read_image_rgb8(bad); });
  EXPECT_EQ(error.rfind(bad.string() + ": corrupt PNG: chunk IDAT at byte ", 0), 0u) << error;
  EXPECT_NE(error.find("fails its CRC"), std::string::npos) << error;
  EXPECT_EQ(err, "");
}

TEST(PngChunks, MissingIendIsTruncation) {
  const auto dir = test::temp_dir("png_iend");
  std::vector<char> bytes = read_all(noisy_png(dir));
  bytes.resize(bytes.size() - 12);  // IEND is the last 12 bytes
  write_all(dir / "bad.png", bytes);
  EXPECT_THROW(check_png_chunks(dir / "bad.png"), InputError);
}

TEST(PngChunks, IntactPngsAndOtherFilesPass) {
  const auto dir = test::temp_dir("png_ok");
  EXPECT_NO_THROW(check_png_chunks(noisy_png(dir)));
  write_all(dir / "notes.txt", {'h', 'i'});
  EXPECT_NO_THROW(check_png_chunks(dir / "notes.txt"));
}

}  // namespace
}  // namespace adf
