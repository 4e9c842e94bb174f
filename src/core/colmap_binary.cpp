// COLMAP's binary model format (src/colmap/scene/reconstruction_io.cc), little-endian:
//   cameras.bin:  uint64 n; n x (int32 id, int32 model_id, uint64 width, uint64 height, double params[])
//   images.bin:   uint64 n; n x (int32 id, double qw qx qy qz, double tx ty tz, int32 camera_id,
//                 NUL-terminated name, uint64 num_points2D, num_points2D x (double x, y, int64 point3D_id))
//   points3D.bin: uint64 n; n x (uint64 id, double xyz[3], uint8 rgb[3], double error,
//                 uint64 track_length, track_length x (int32 image_id, int32 point2D_idx))
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "colmap_io.h"

namespace adf::detail {
namespace {

namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little, "COLMAP binary I/O assumes a little-endian host");

// A cursor over a whole binary file; every read names the record for a truncation message.
class BinaryReader {
 public:
  explicit BinaryReader(const fs::path& path) : file_(path.string()), data_(read_text_file(path)) {}

  template <typename T>
  T read(const std::string& what) {
    require(sizeof(T), what);
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string read_name(const std::string& what) {
    const std::size_t end = data_.find('\0', pos_);
    if (end == std::string::npos) truncated(what + " (no terminating NUL)");
    std::string name = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return name;
  }
  void skip(std::uint64_t count, std::size_t record_size, const std::string& what) {
    if (count > (data_.size() - pos_) / record_size) truncated(what);
    pos_ += static_cast<std::size_t>(count) * record_size;
  }
  const std::string& file() const { return file_; }

 private:
  void require(std::size_t n, const std::string& what) {
    if (data_.size() - pos_ < n) truncated(what);
  }
  [[noreturn]] void truncated(const std::string& what) const {
    throw_input_error(file_, "byte " + std::to_string(pos_),
                      "truncated file: ended while reading " + what + " (file size " + std::to_string(data_.size()) +
                          " bytes)");
  }

  std::string file_;
  std::string data_;
  std::size_t pos_ = 0;
};

std::string record(const char* kind, std::uint64_t i, std::uint64_t n, const char* field) {
  return std::string(kind) + " " + std::to_string(i) + " of " + std::to_string(n) + " (" + field + ")";
}

std::vector<ColmapCamera> read_cameras(const fs::path& path) {
  BinaryReader r(path);
  const std::uint64_t n = r.read<std::uint64_t>("the camera count");
  std::vector<ColmapCamera> cameras;
  for (std::uint64_t i = 0; i < n; ++i) {
    ColmapCamera c;
    c.id = r.read<std::int32_t>(record("camera", i, n, "id"));
    const auto model_id = r.read<std::int32_t>(record("camera", i, n, "model_id"));
    const auto width = r.read<std::uint64_t>(record("camera", i, n, "width"));
    const auto height = r.read<std::uint64_t>(record("camera", i, n, "height"));
    const CameraModel model = colmap_model_from_id(model_id, r.file(), c.id);
    std::vector<double> params(static_cast<std::size_t>(camera_model_num_params(model)));
    for (double& p : params) p = r.read<double>(record("camera", i, n, "params"));
    constexpr auto kMaxSize = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
    if (width > kMaxSize || height > kMaxSize)
      throw_input_error(r.file(), "camera " + std::to_string(c.id), "image size out of range");
    c.camera = Camera::from_colmap_params(model, static_cast<int>(width), static_cast<int>(height), params,
                                          r.file() + ": camera " + std::to_string(c.id));
    cameras.push_back(c);
  }
  return cameras;
}

std::vector<ColmapImage> read_images(const fs::path& path) {
  BinaryReader r(path);
  const std::uint64_t n = r.read<std::uint64_t>("the image count");
  std::vector<ColmapImage> images;
  for (std::uint64_t i = 0; i < n; ++i) {
    ColmapImage im;
    im.id = r.read<std::int32_t>(record("image", i, n, "id"));
    for (int k = 0; k < 4; ++k) im.qvec[k] = r.read<double>(record("image", i, n, "qvec"));
    for (int k = 0; k < 3; ++k) im.tvec[k] = r.read<double>(record("image", i, n, "tvec"));
    im.camera_id = r.read<std::int32_t>(record("image", i, n, "camera_id"));
    im.name = r.read_name(record("image", i, n, "name"));
    const auto num_points2d = r.read<std::uint64_t>(record("image", i, n, "num_points2D"));
    r.skip(num_points2d, 24, record("image", i, n, "points2D"));
    images.push_back(std::move(im));
  }
  return images;
}

void read_points(const fs::path& path, ColmapModel& model) {
  BinaryReader r(path);
  const std::uint64_t n = r.read<std::uint64_t>("the point count");
  std::vector<Eigen::Vector3d>& points = model.points;
  for (std::uint64_t i = 0; i < n; ++i) {
    r.read<std::uint64_t>(record("point", i, n, "id"));
    Eigen::Vector3d xyz;
    for (int k = 0; k < 3; ++k) xyz[k] = r.read<double>(record("point", i, n, "xyz"));
    r.skip(3, 1, record("point", i, n, "rgb"));
    r.read<double>(record("point", i, n, "error"));
    const auto track_length = r.read<std::uint64_t>(record("point", i, n, "track_length"));
    std::vector<int> image_ids;
    image_ids.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(track_length, 4096)));
    for (std::uint64_t k = 0; k < track_length; ++k) {
      image_ids.push_back(r.read<std::int32_t>(record("point", i, n, "track image_id")));
      r.read<std::int32_t>(record("point", i, n, "track point2D_idx"));
    }
    if (!xyz.allFinite()) throw_input_error(r.file(), "point " + std::to_string(i), "expected finite coordinates");
    points.push_back(xyz);
    model.point_image_ids.push_back(std::move(image_ids));
  }
}

class BinaryWriter {
 public:
  template <typename T>
  void put(T value) {
    const auto* bytes = reinterpret_cast<const char*>(&value);
    data_.append(bytes, sizeof(T));
  }
  void put_name(const std::string& name) {
    data_ += name;
    data_ += '\0';
  }
  void write(const fs::path& path) const {
    write_atomically(path, [&](const fs::path& tmp) {
      std::ofstream out(tmp, std::ios::binary);
      out.write(data_.data(), static_cast<std::streamsize>(data_.size()));
      out.close();
      if (!out) throw std::runtime_error("cannot write " + tmp.string());
    });
  }

 private:
  std::string data_;
};

}  // namespace

ColmapModel read_colmap_binary(const fs::path& model_dir) {
  ColmapModel model;
  model.cameras = read_cameras(model_dir / "cameras.bin");
  model.images = read_images(model_dir / "images.bin");
  if (fs::is_regular_file(model_dir / "points3D.bin")) read_points(model_dir / "points3D.bin", model);
  return model;
}

void write_colmap_binary(const fs::path& model_dir, const ColmapModel& model) {
  BinaryWriter cameras;
  cameras.put<std::uint64_t>(model.cameras.size());
  for (const ColmapCamera& c : model.cameras) {
    cameras.put<std::int32_t>(c.id);
    cameras.put<std::int32_t>(camera_model_colmap_id(c.camera.model));
    cameras.put<std::uint64_t>(static_cast<std::uint64_t>(c.camera.width));
    cameras.put<std::uint64_t>(static_cast<std::uint64_t>(c.camera.height));
    for (double p : c.camera.colmap_params()) cameras.put<double>(p);
  }
  BinaryWriter images;
  images.put<std::uint64_t>(model.images.size());
  for (const ColmapImage& im : model.images) {
    images.put<std::int32_t>(im.id);
    for (int k = 0; k < 4; ++k) images.put<double>(im.qvec[k]);
    for (int k = 0; k < 3; ++k) images.put<double>(im.tvec[k]);
    images.put<std::int32_t>(im.camera_id);
    images.put_name(im.name);
    images.put<std::uint64_t>(0);  // no 2D observations
  }
  BinaryWriter points;
  points.put<std::uint64_t>(model.points.size());
  const std::vector<int> no_track;
  for (std::size_t i = 0; i < model.points.size(); ++i) {
    points.put<std::uint64_t>(i + 1);
    for (int k = 0; k < 3; ++k) points.put<double>(model.points[i][k]);
    for (int k = 0; k < 3; ++k) points.put<std::uint8_t>(0);
    points.put<double>(-1.0);  // reprojection error unknown
    const std::vector<int>& track = i < model.point_image_ids.size() ? model.point_image_ids[i] : no_track;
    points.put<std::uint64_t>(track.size());
    for (const int image_id : track) {
      points.put<std::int32_t>(image_id);
      points.put<std::int32_t>(-1);  // no 2D observation is written
    }
  }
  cameras.write(model_dir / "cameras.bin");
  images.write(model_dir / "images.bin");
  points.write(model_dir / "points3D.bin");
}

}  // namespace adf::detail
