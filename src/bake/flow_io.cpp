#include "adf/bake/flow_io.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/image.h"
#include "png16.h"

namespace adf::bake {
namespace {

std::vector<char> read_bytes(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw_input_error(path.string(), "", "flow file does not exist");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path.string(), "", "cannot open file for reading");
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path.string());
  });
}

std::uint32_t byteswap32(std::uint32_t x) {
  return ((x & 0xffu) << 24) | ((x & 0xff00u) << 8) | ((x >> 8) & 0xff00u) | (x >> 24);
}

// Little-endian float32 / int32 from / to raw bytes, on any host.
template <typename T>
T load_le(const char* p) {
  static_assert(sizeof(T) == 4);
  std::uint32_t bits;
  std::memcpy(&bits, p, 4);
  if constexpr (std::endian::native == std::endian::big) bits = byteswap32(bits);
  T value;
  std::memcpy(&value, &bits, 4);
  return value;
}

template <typename T>
void append_le(std::vector<char>& out, T value) {
  static_assert(sizeof(T) == 4);
  std::uint32_t bits;
  std::memcpy(&bits, &value, 4);
  if constexpr (std::endian::native == std::endian::big) bits = byteswap32(bits);
  const std::size_t at = out.size();
  out.resize(at + 4);
  std::memcpy(out.data() + at, &bits, 4);
}

void check_flow_shape(const FlowField& flow) {
  ADF_CHECK(flow.width > 0 && flow.height > 0, "flow field is empty");
  ADF_CHECK(flow.uv.size() == flow.num_pixels() * 2, "flow uv size");
  ADF_CHECK(flow.valid.empty() || flow.valid.size() == flow.num_pixels(), "flow valid size");
}

bool is_unknown(float u, float v) {
  return !std::isfinite(u) || !std::isfinite(v) || std::fabs(u) >= kUnknownFlowThresholdPx ||
         std::fabs(v) >= kUnknownFlowThresholdPx;
}

// Adds a mask only when some pixel is unknown.
void mark_unknown_invalid(FlowField& flow) {
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    if (is_unknown(flow.uv[2 * i], flow.uv[2 * i + 1])) {
      flow.ensure_valid_mask();
      flow.valid[i] = 0;
    }
  }
}

std::uint16_t kitti_encode(float flow_px) {
  if (!std::isfinite(flow_px)) return 1u << 15;
  const float clamped = std::clamp(flow_px, kKittiMinFlowPx, kKittiMaxFlowPx);
  // In double: u * 64 + 2^15 needs more than float's 24 bits to round correctly.
  return static_cast<std::uint16_t>(std::lround(static_cast<double>(clamped) * 64.0 + 32768.0));
}

}  // namespace

// ---------------------------------------------------------------- KITTI 16-bit PNG

void write_flow_kitti_png(const std::filesystem::path& path, const FlowField& flow) {
  check_flow_shape(flow);
  std::vector<std::uint16_t> pixels(flow.num_pixels() * 3);
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    const float u = flow.uv[2 * i], v = flow.uv[2 * i + 1];
    const bool finite = std::isfinite(u) && std::isfinite(v);
    const bool valid = finite && (flow.valid.empty() || flow.valid[i] != 0);
    pixels[3 * i + 0] = finite ? kitti_encode(u) : std::uint16_t{1u << 15};
    pixels[3 * i + 1] = finite ? kitti_encode(v) : std::uint16_t{1u << 15};
    pixels[3 * i + 2] = valid ? 1 : 0;
  }
  write_png16(path, flow.width, flow.height, 3, pixels);
}

FlowField read_flow_kitti_png(const std::filesystem::path& path) {
  const Png16 png = read_png16(path, 3, "KITTI flow PNG", "3 channels (u, v, valid)");
  const std::vector<std::uint16_t>& pixels = png.pixels;
  FlowField flow(png.width, png.height, true);
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    flow.uv[2 * i] = (static_cast<float>(pixels[3 * i]) - 32768.0f) / 64.0f;
    flow.uv[2 * i + 1] = (static_cast<float>(pixels[3 * i + 1]) - 32768.0f) / 64.0f;
    flow.valid[i] = pixels[3 * i + 2] != 0 ? 1 : 0;
  }
  return flow;
}

// ---------------------------------------------------------------- Middlebury .flo

void write_flow_flo(const std::filesystem::path& path, const FlowField& flow) {
  check_flow_shape(flow);
  std::vector<char> bytes;
  bytes.reserve(12 + flow.num_pixels() * 8);
  append_le(bytes, kFloMagic);
  append_le(bytes, static_cast<std::int32_t>(flow.width));
  append_le(bytes, static_cast<std::int32_t>(flow.height));
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    const bool valid = flow.valid.empty() || flow.valid[i] != 0;
    append_le(bytes, valid ? flow.uv[2 * i] : kUnknownFlowPx);
    append_le(bytes, valid ? flow.uv[2 * i + 1] : kUnknownFlowPx);
  }
  write_bytes(path, bytes);
}

FlowField read_flow_flo(const std::filesystem::path& path) {
  const std::string name = path.string();
  const std::vector<char> bytes = read_bytes(path);
  if (bytes.size() < 12)
    throw_input_error(name, "header", "truncated .flo file: " + std::to_string(bytes.size()) +
                                          " bytes, expected at least 12");
  const float magic = load_le<float>(bytes.data());
  if (magic != kFloMagic)
    throw_input_error(name, "magic", "not a Middlebury .flo file (expected 202021.25, got " +
                                         std::to_string(magic) + ")");
  const std::int32_t w = load_le<std::int32_t>(bytes.data() + 4);
  const std::int32_t h = load_le<std::int32_t>(bytes.data() + 8);
  if (w <= 0 || h <= 0 || w > (1 << 16) || h > (1 << 16))
    throw_input_error(name, "size", "expected a positive width and height up to 65536, got " +
                                        std::to_string(w) + "x" + std::to_string(h));
  const std::size_t expected = 12 + static_cast<std::size_t>(w) * h * 8;
  if (bytes.size() != expected)
    throw_input_error(name, "data", (bytes.size() < expected ? "truncated" : "size mismatch") +
                                        std::string(": expected ") + std::to_string(expected) +
                                        " bytes for " + std::to_string(w) + "x" + std::to_string(h) +
                                        " flow, got " + std::to_string(bytes.size()));
  FlowField flow(w, h, false);
  for (std::size_t i = 0; i < flow.uv.size(); ++i) flow.uv[i] = load_le<float>(bytes.data() + 12 + 4 * i);
  mark_unknown_invalid(flow);
  return flow;
}

// ---------------------------------------------------------------- PFM

void write_pfm(const std::filesystem::path& path, const ImageF& image) {
  ADF_CHECK(image.channels == 1 || image.channels == 3, "PFM holds 1 or 3 channels");
  ADF_CHECK(image.width > 0 && image.height > 0, "PFM image is empty");
  ADF_CHECK(image.data.size() == static_cast<std::size_t>(image.width) * image.height * image.channels,
            "image size");
  const std::string header = std::string(image.channels == 3 ? "PF" : "Pf") + "\n" +
                             std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1.0\n";
  std::vector<char> bytes(header.begin(), header.end());
  const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
  bytes.reserve(bytes.size() + row * image.height * 4);
  for (int y = image.height - 1; y >= 0; --y)
    for (std::size_t k = 0; k < row; ++k) append_le(bytes, image.data[static_cast<std::size_t>(y) * row + k]);
  write_bytes(path, bytes);
}

ImageF read_pfm(const std::filesystem::path& path) {
  const std::string name = path.string();
  const std::vector<char> bytes = read_bytes(path);
  // Header: four whitespace-separated tokens (type, width, height, scale), then exactly one
  // whitespace byte before the data (width and height may sit on one line or two).
  std::size_t pos = 0;
  auto next_token = [&](const char* what) {
    while (pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
    const std::size_t start = pos;
    while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos])) && pos - start < 32) ++pos;
    if (start == pos || pos >= bytes.size())
      throw_input_error(name, "header", std::string("truncated PFM header: missing ") + what);
    if (!std::isspace(static_cast<unsigned char>(bytes[pos])))
      throw_input_error(name, "header", std::string("malformed PFM header: ") + what + " is too long");
    return std::string(bytes.data() + start, pos - start);
  };
  const std::string type = next_token("type");
  if (type != "PF" && type != "Pf")
    throw_input_error(name, "header", "not a PFM file (expected 'PF' or 'Pf', got '" + type.substr(0, 8) + "')");
  const int channels = type == "PF" ? 3 : 1;
  auto parse_int = [&](const std::string& token, const char* what) {
    const bool digits = !token.empty() && std::all_of(token.begin(), token.end(), [](char c) {
      return c >= '0' && c <= '9';
    });
    if (!digits || token.size() > 6)
      throw_input_error(name, "header", std::string("malformed PFM ") + what + " '" + token + "'");
    return std::stoi(token);
  };
  const int w = parse_int(next_token("width"), "width");
  const int h = parse_int(next_token("height"), "height");
  const std::string scale_token = next_token("scale");
  double scale = 0.0;
  try {
    std::size_t used = 0;
    scale = std::stod(scale_token, &used);
    if (used != scale_token.size()) scale = 0.0;
  } catch (const std::exception&) {
    scale = 0.0;
  }
  if (scale == 0.0 || !std::isfinite(scale))
    throw_input_error(name, "header", "malformed PFM scale '" + scale_token + "' (expected a non-zero number)");
  if (w <= 0 || h <= 0) throw_input_error(name, "header", "PFM image has no pixels");
  ++pos;  // the single whitespace byte ending the header
  const bool little = scale < 0.0;
  const std::size_t count = static_cast<std::size_t>(w) * h * channels;
  const std::size_t available = bytes.size() - pos;
  if (available != count * 4)
    throw_input_error(name, "data", (available < count * 4 ? "truncated" : "size mismatch") +
                                        std::string(": expected ") + std::to_string(count * 4) +
                                        " bytes for " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                                        std::to_string(channels) + " floats, got " + std::to_string(available));
  ImageF image(w, h, channels);
  const std::size_t row = static_cast<std::size_t>(w) * channels;
  const bool swap = little != (std::endian::native == std::endian::little);
  for (int y = 0; y < h; ++y) {
    const char* src = bytes.data() + pos + static_cast<std::size_t>(h - 1 - y) * row * 4;
    for (std::size_t k = 0; k < row; ++k) {
      std::uint32_t bits;
      std::memcpy(&bits, src + 4 * k, 4);
      if (swap) bits = byteswap32(bits);
      std::memcpy(&image.data[static_cast<std::size_t>(y) * row + k], &bits, 4);
    }
  }
  return image;
}

void write_flow_pfm(const std::filesystem::path& path, const FlowField& flow) {
  check_flow_shape(flow);
  ImageF image(flow.width, flow.height, 3);
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    const bool valid = flow.valid.empty() || flow.valid[i] != 0;
    image.data[3 * i + 0] = valid ? flow.uv[2 * i] : kUnknownFlowPx;
    image.data[3 * i + 1] = valid ? flow.uv[2 * i + 1] : kUnknownFlowPx;
    image.data[3 * i + 2] = valid ? 1.0f : 0.0f;
  }
  write_pfm(path, image);
}

FlowField read_flow_pfm(const std::filesystem::path& path) {
  const ImageF image = read_pfm(path);
  if (image.channels != 3)
    throw_input_error(path.string(), "header", "expected a 3-channel 'PF' flow file, got a 1-channel 'Pf' file");
  FlowField flow(image.width, image.height, false);
  for (std::size_t i = 0; i < flow.num_pixels(); ++i) {
    flow.uv[2 * i] = image.data[3 * i];
    flow.uv[2 * i + 1] = image.data[3 * i + 1];
  }
  mark_unknown_invalid(flow);
  return flow;
}

}  // namespace adf::bake
