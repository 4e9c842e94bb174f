#include "adf/core/image.h"

#include <gtest/gtest.h>

#include <fstream>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "support/test_support.h"

namespace adf {
namespace {

TEST(Image, PngRoundTripIsExact) {
  const auto dir = test::temp_dir("png");
  Image8 img(7, 5);
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = static_cast<std::uint8_t>((i * 37) % 256);
  write_png(dir / "a.png", img);
  const Image8 back = read_image_rgb8(dir / "a.png");
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.rgb, img.rgb);
  EXPECT_EQ(read_image_size(dir / "a.png"), Eigen::Vector2i(7, 5));
  // No temporary is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(Image, ExrRoundTripIsExact) {
  const auto dir = test::temp_dir("exr");
  ImageF img(6, 4, 2);
  img.channel_names = {"Z", "A"};
  for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = 0.1f * static_cast<float>(i) + 1e-3f;
  write_exr(dir / "d.exr", img);
  const ImageF back = read_image_float(dir / "d.exr");
  ASSERT_EQ(back.channels, 2);
  const int z = back.channel("Z"), a = back.channel("A");
  ASSERT_GE(z, 0);
  ASSERT_GE(a, 0);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      // Exact: float32 EXR with lossless zip compression.
      EXPECT_EQ(back.at(x, y, z), img.at(x, y, 0));
      EXPECT_EQ(back.at(x, y, a), img.at(x, y, 1));
    }
}

TEST(Image, DownscaleAveragesBoxes) {
  Image8 img(4, 2);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 2; ++y) img.pixel(x, y)[0] = static_cast<std::uint8_t>(x < 2 ? 10 : 200 + y);
  const Image8 half = downscale_box(img, 2);
  ASSERT_EQ(half.width, 2);
  ASSERT_EQ(half.height, 1);
  EXPECT_EQ(half.pixel(0, 0)[0], 10);
  EXPECT_EQ(half.pixel(1, 0)[0], 201);  // (200 + 200 + 201 + 201) / 4 = 200.5 rounds to 201
}

TEST(Image, MissingAndUnreadableFilesAreInputErrors) {
  const auto dir = test::temp_dir("bad");
  EXPECT_THROW(read_image_rgb8(dir / "nope.png"), InputError);
  std::ofstream(dir / "junk.png") << "this is not a png";
  try {
    read_image_rgb8(dir / "junk.png");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.png"), std::string::npos);
  }
}

TEST(AtomicFile, FailedWriteLeavesNothing) {
  const auto dir = test::temp_dir("atomic");
  write_text_atomically(dir / "keep.txt", "old");
  EXPECT_THROW(write_atomically(dir / "keep.txt",
                                [](const std::filesystem::path& tmp) {
                                  std::ofstream(tmp) << "partial";
                                  throw std::runtime_error("killed");
                                }),
               std::runtime_error);
  EXPECT_EQ(read_text_file(dir / "keep.txt"), "old");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

}  // namespace
}  // namespace adf
