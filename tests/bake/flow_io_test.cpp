#include "adf/bake/flow_io.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "adf/core/error.h"
#include "adf/core/image.h"
#include "adf/core/random.h"
#include "support/test_support.h"

namespace adf::bake {
namespace {

FlowField random_flow(int w, int h, float range, std::uint64_t seed) {
  Pcg32 rng(seed);
  FlowField flow(w, h, true);
  for (float& value : flow.uv) value = (2.0f * rng.next_float() - 1.0f) * range;
  for (auto& v : flow.valid) v = rng.next_below(4) != 0 ? 1 : 0;
  return flow;
}

std::vector<char> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const std::filesystem::path& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void append_float_be(std::vector<char>& out, float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, 4);
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((bits >> shift) & 0xffu));
}

// Expects an InputError whose message names the file.
TEST(FlowIo, KittiRoundTripQuantisesTo1Over64) {
  const auto dir = test::temp_dir("kitti");
  FlowField flow = random_flow(23, 17, 300.0f, 7);
  flow.set(0, 0, 700.0f, -900.0f);  // beyond the representable range: clamped
  flow.set(1, 0, std::numeric_limits<float>::quiet_NaN(), 2.0f);
  flow.valid[1] = 1;
  write_flow_kitti_png(dir / "f.png", flow);
  const FlowField back = read_flow_kitti_png(dir / "f.png");
  ASSERT_EQ(back.width, 23);
  ASSERT_EQ(back.height, 17);
  ASSERT_TRUE(back.has_valid());
  for (int y = 0; y < flow.height; ++y)
    for (int x = 0; x < flow.width; ++x) {
      if (x == 1 && y == 0) continue;
      for (int c = 0; c < 2; ++c) {
        const float expected = std::clamp(flow.uv[flow.index(x, y) * 2 + c], kKittiMinFlowPx, kKittiMaxFlowPx);
        // 1/128: rounding to the nearest 1/64 px (+ float rounding of values up to 512).
        EXPECT_NEAR(back.uv[back.index(x, y) * 2 + c], expected, 1.0 / 128.0 + 1e-5);
      }
      EXPECT_EQ(back.is_valid(x, y), flow.is_valid(x, y));
    }
  EXPECT_EQ(back.u(0, 0), kKittiMaxFlowPx);
  EXPECT_EQ(back.v(0, 0), kKittiMinFlowPx);
  EXPECT_FALSE(back.is_valid(1, 0));  // non-finite flow is invalid
  EXPECT_EQ(back.u(1, 0), 0.0f);
}

TEST(FlowIo, KittiChannelsAreUThenVThenValidInFileOrder) {
  const auto dir = test::temp_dir("kitti_order");
  FlowField flow(2, 1, true);
  flow.set(0, 0, 1.5f, -2.25f);
  flow.set(1, 0, -3.0f, 4.0f);
  flow.valid[1] = 0;
  write_flow_kitti_png(dir / "f.png", flow);
  // Read the PNG as a plain image (OpenImageIO gives the file's R, G, B order, as RAFT gets
  // after cv2's BGR is reversed) and undo the 16-bit normalisation.
  const ImageF raw = read_image_float(dir / "f.png");
  ASSERT_EQ(raw.channels, 3);
  auto value = [&](int x, int c) { return std::lround(raw.at(x, 0, c) * 65535.0f); };
  EXPECT_EQ(value(0, 0), 32768 + 96);   // u = 1.5 * 64
  EXPECT_EQ(value(0, 1), 32768 - 144);  // v = -2.25 * 64
  EXPECT_EQ(value(0, 2), 1);
  EXPECT_EQ(value(1, 0), 32768 - 192);
  EXPECT_EQ(value(1, 1), 32768 + 256);
  EXPECT_EQ(value(1, 2), 0);
  const FlowField back = read_flow_kitti_png(dir / "f.png");
  EXPECT_EQ(back.u(0, 0), 1.5f);  // exact: multiples of 1/64
  EXPECT_EQ(back.v(0, 0), -2.25f);
}

TEST(FlowIo, FloRoundTripIsExactAndMarksInvalidAsUnknown) {
  const auto dir = test::temp_dir("flo");
  const FlowField flow = random_flow(13, 9, 1000.0f, 11);
  write_flow_flo(dir / "f.flo", flow);
  const std::vector<char> bytes = file_bytes(dir / "f.flo");
  ASSERT_EQ(bytes.size(), 12u + 13u * 9u * 8u);
  EXPECT_EQ(std::string(bytes.data(), 4), "PIEH");  // 202021.25 as little-endian float32
  const FlowField back = read_flow_flo(dir / "f.flo");
  ASSERT_EQ(back.width, 13);
  ASSERT_EQ(back.height, 9);
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    const bool valid = flow.valid[i] != 0;
    EXPECT_EQ(back.valid.empty() || back.valid[i] != 0, valid);
    EXPECT_EQ(back.uv[2 * i], valid ? flow.uv[2 * i] : kUnknownFlowPx);  // exact float32
    EXPECT_EQ(back.uv[2 * i + 1], valid ? flow.uv[2 * i + 1] : kUnknownFlowPx);
  }
  // Without invalid pixels no mask is created.
  FlowField all_valid(4, 3, false);
  all_valid.set(2, 1, -0.125f, 33.0f);
  write_flow_flo(dir / "g.flo", all_valid);
  const FlowField g = read_flow_flo(dir / "g.flo");
  EXPECT_FALSE(g.has_valid());
  EXPECT_EQ(g.uv, all_valid.uv);
}

TEST(FlowIo, PfmFlowRoundTripStoresRowsBottomUp) {
  const auto dir = test::temp_dir("pfm");
  const FlowField flow = random_flow(6, 5, 50.0f, 3);
  write_flow_pfm(dir / "f.pfm", flow);
  const std::vector<char> bytes = file_bytes(dir / "f.pfm");
  const std::string header = "PF\n6 5\n-1.0\n";
  ASSERT_EQ(bytes.size(), header.size() + 6u * 5u * 3u * 4u);
  EXPECT_EQ(std::string(bytes.data(), header.size()), header);
  // The first stored pixel is the bottom-left one (little-endian float32 on this host).
  static_assert(std::endian::native == std::endian::little);
  float first[3];
  std::memcpy(first, bytes.data() + header.size(), sizeof(first));
  const bool valid = flow.is_valid(0, 4);
  EXPECT_EQ(first[0], valid ? flow.u(0, 4) : kUnknownFlowPx);
  EXPECT_EQ(first[2], valid ? 1.0f : 0.0f);
  const FlowField back = read_flow_pfm(dir / "f.pfm");
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 6; ++x) {
      EXPECT_EQ(back.is_valid(x, y), flow.is_valid(x, y));
      if (flow.is_valid(x, y)) {
        EXPECT_EQ(back.u(x, y), flow.u(x, y));  // exact float32
        EXPECT_EQ(back.v(x, y), flow.v(x, y));
      }
    }
}

TEST(FlowIo, PfmReadsBigEndianAndGreyscale) {
  const auto dir = test::temp_dir("pfm_be");
  // A 2x2 'Pf' big-endian file (scale +1), rows bottom-up: bottom row 1, 2; top row 3, 4.
  const std::string header = "Pf\n2 2\n1.0\n";
  std::vector<char> bytes(header.begin(), header.end());
  for (float v : {1.0f, 2.0f, 3.0f, 4.0f}) append_float_be(bytes, v);
  write_file(dir / "g.pfm", bytes);
  const ImageF image = read_pfm(dir / "g.pfm");
  ASSERT_EQ(image.channels, 1);
  EXPECT_EQ(image.at(0, 0), 3.0f);
  EXPECT_EQ(image.at(1, 0), 4.0f);
  EXPECT_EQ(image.at(0, 1), 1.0f);
  EXPECT_EQ(image.at(1, 1), 2.0f);
  // Round trip of our own 1-channel writer.
  write_pfm(dir / "h.pfm", image);
  EXPECT_EQ(read_pfm(dir / "h.pfm").data, image.data);
  // A greyscale file is not a flow file.
  test::expect_input_error_naming(dir / "g.pfm", [](const auto& p) { read_flow_pfm(p); }, "3-channel");
}

TEST(FlowIo, BadFilesAreInputErrorsNamingTheFile) {
  const auto dir = test::temp_dir("bad_flow");
  const FlowField flow = random_flow(4, 3, 5.0f, 5);
  write_flow_flo(dir / "ok.flo", flow);
  std::vector<char> bytes = file_bytes(dir / "ok.flo");

  std::vector<char> wrong_magic = bytes;
  wrong_magic[0] = 'X';
  write_file(dir / "magic.flo", wrong_magic);
  test::expect_input_error_naming(dir / "magic.flo", [](const auto& p) { read_flow_flo(p); }, "magic");

  write_file(dir / "short.flo", std::vector<char>(bytes.begin(), bytes.end() - 5));
  test::expect_input_error_naming(dir / "short.flo", [](const auto& p) { read_flow_flo(p); }, "truncated");
  write_file(dir / "header.flo", std::vector<char>(bytes.begin(), bytes.begin() + 6));
  test::expect_input_error_naming(dir / "header.flo", [](const auto& p) { read_flow_flo(p); }, "truncated");

  std::vector<char> longer = bytes;
  longer.resize(bytes.size() + 8, 0);
  write_file(dir / "long.flo", longer);
  test::expect_input_error_naming(dir / "long.flo", [](const auto& p) { read_flow_flo(p); }, "size mismatch");

  test::expect_input_error_naming(dir / "missing.flo", [](const auto& p) { read_flow_flo(p); }, "does not exist");

  write_flow_pfm(dir / "ok.pfm", flow);
  std::vector<char> pfm = file_bytes(dir / "ok.pfm");
  write_file(dir / "short.pfm", std::vector<char>(pfm.begin(), pfm.end() - 1));
  test::expect_input_error_naming(dir / "short.pfm", [](const auto& p) { read_flow_pfm(p); }, "truncated");
  std::vector<char> not_pfm = pfm;
  not_pfm[1] = 'X';
  write_file(dir / "type.pfm", not_pfm);
  test::expect_input_error_naming(dir / "type.pfm", [](const auto& p) { read_flow_pfm(p); }, "not a PFM");
  const std::string bad_size = "PF\n4 x3\n-1.0\n";
  write_file(dir / "dims.pfm", std::vector<char>(bad_size.begin(), bad_size.end()));
  test::expect_input_error_naming(dir / "dims.pfm", [](const auto& p) { read_flow_pfm(p); }, "malformed");

  Image8 eight_bit(4, 3);
  write_png(dir / "eight.png", eight_bit);
  test::expect_input_error_naming(dir / "eight.png", [](const auto& p) { read_flow_kitti_png(p); }, "16-bit");
  test::expect_input_error_naming(dir / "missing.png", [](const auto& p) { read_flow_kitti_png(p); }, "does not exist");

  // A truncated KITTI PNG: adf's one line, and nothing from libpng (core/png_chunks.h).
  write_flow_kitti_png(dir / "big.png", random_flow(64, 48, 300.0f, 9));
  std::vector<char> kitti = file_bytes(dir / "big.png");
  ASSERT_GT(kitti.size(), 4000u);
  write_file(dir / "cut.png", std::vector<char>(kitti.begin(), kitti.begin() + 2000));
  testing::internal::CaptureStderr();
  test::expect_input_error_naming(
      dir / "cut.png", [](const auto& p) { read_flow_kitti_png(p); }, "truncated PNG");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace adf::bake
