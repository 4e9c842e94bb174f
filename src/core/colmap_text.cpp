// COLMAP's text model format (doc/format.rst): cameras.txt, images.txt (two lines per image, the
// second, the POINTS2D line, may be empty), points3D.txt; '#' starts a comment line.
#include <charconv>
#include <cstdio>
#include <sstream>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "colmap_io.h"

namespace adf::detail {
namespace {

namespace fs = std::filesystem;

// What separates tokens: the characters std::isspace accepts, as istream >> reads them.
constexpr const char* kSpace = " \t\n\v\f\r";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream in(line);
  for (std::string t; in >> t;) tokens.push_back(t);
  return tokens;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(kSpace);
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(kSpace) - b + 1);
}

// One text file, line by line, with the line number for messages.
class LineReader {
 public:
  explicit LineReader(const fs::path& path) : file_(path.string()), in_(read_text_file(path)) {}
  // The next line that is neither empty nor a comment; false at the end.
  bool next_record(std::string& line) {
    while (next_line(line)) {
      if (!line.empty() && line[0] != '#') return true;
    }
    return false;
  }
  bool next_line(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_number_;
    line = trim(line);
    return true;
  }
  std::string where() const { return "line " + std::to_string(line_number_); }
  const std::string& file() const { return file_; }

  template <typename T>
  T parse(const std::string& token, const std::string& what) const {
    T value{};
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size())
      throw_input_error(file_, where(), "expected " + what + " to be a number, got '" + token + "'");
    return value;
  }

 private:
  std::string file_;
  std::istringstream in_;
  int line_number_ = 0;
};

void expect_tokens(const LineReader& r, const std::vector<std::string>& t, std::size_t n, const char* layout) {
  if (t.size() < n)
    throw_input_error(r.file(), r.where(),
                      "expected " + std::string(layout) + " (" + std::to_string(n) + " values), got " +
                          std::to_string(t.size()));
}

std::vector<ColmapCamera> read_cameras(const fs::path& path) {
  LineReader r(path);
  std::vector<ColmapCamera> cameras;
  for (std::string line; r.next_record(line);) {
    const std::vector<std::string> t = split(line);
    expect_tokens(r, t, 4, "CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    ColmapCamera c;
    c.id = r.parse<int>(t[0], "CAMERA_ID");
    const CameraModel model = colmap_model_from_name(t[1], r.file() + ": " + r.where(), c.id);
    const int width = r.parse<int>(t[2], "WIDTH");
    const int height = r.parse<int>(t[3], "HEIGHT");
    std::vector<double> params;
    for (std::size_t i = 4; i < t.size(); ++i) params.push_back(r.parse<double>(t[i], "PARAMS[" + std::to_string(i - 4) + "]"));
    c.camera = Camera::from_colmap_params(model, width, height, params,
                                          r.file() + ": " + r.where() + ": camera " + std::to_string(c.id));
    cameras.push_back(c);
  }
  return cameras;
}

std::vector<ColmapImage> read_images(const fs::path& path) {
  LineReader r(path);
  std::vector<ColmapImage> images;
  for (std::string line; r.next_record(line);) {
    const std::vector<std::string> t = split(line);
    expect_tokens(r, t, 10, "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    ColmapImage im;
    im.id = r.parse<int>(t[0], "IMAGE_ID");
    constexpr const char* kNames[] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    for (int i = 0; i < 4; ++i) im.qvec[i] = r.parse<double>(t[1 + static_cast<std::size_t>(i)], kNames[i]);
    for (int i = 0; i < 3; ++i) im.tvec[i] = r.parse<double>(t[5 + static_cast<std::size_t>(i)], kNames[4 + i]);
    im.camera_id = r.parse<int>(t[8], "CAMERA_ID");
    // NAME is the rest of the line (names with spaces survive). split found 10 tokens with the
    // same separators, so the 9th field ends before the line does.
    std::size_t pos = 0;
    for (int field = 0; field < 9; ++field) {
      pos = line.find_first_not_of(kSpace, pos);
      pos = line.find_first_of(kSpace, pos);
    }
    im.name = trim(line.substr(pos));
    std::string points2d;
    r.next_line(points2d);  // the POINTS2D line (its observations are not needed)
    images.push_back(std::move(im));
  }
  return images;
}

void read_points(const fs::path& path, ColmapModel& model) {
  LineReader r(path);
  for (std::string line; r.next_record(line);) {
    const std::vector<std::string> t = split(line);
    expect_tokens(r, t, 8, "POINT3D_ID X Y Z R G B ERROR TRACK[]");
    const Eigen::Vector3d xyz(r.parse<double>(t[1], "X"), r.parse<double>(t[2], "Y"), r.parse<double>(t[3], "Z"));
    if (!xyz.allFinite()) throw_input_error(r.file(), r.where(), "expected finite point coordinates");
    if ((t.size() - 8) % 2 != 0)
      throw_input_error(r.file(), r.where(), "expected TRACK[] as IMAGE_ID POINT2D_IDX pairs, got an odd count");
    std::vector<int> image_ids;
    for (std::size_t k = 8; k + 1 < t.size(); k += 2) image_ids.push_back(r.parse<int>(t[k], "TRACK IMAGE_ID"));
    model.points.push_back(xyz);
    model.point_image_ids.push_back(std::move(image_ids));
  }
}

// %.17g: doubles survive the round trip exactly.
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

ColmapModel read_colmap_text(const fs::path& model_dir) {
  ColmapModel model;
  model.cameras = read_cameras(model_dir / "cameras.txt");
  model.images = read_images(model_dir / "images.txt");
  if (fs::is_regular_file(model_dir / "points3D.txt")) read_points(model_dir / "points3D.txt", model);
  return model;
}

void write_colmap_text(const fs::path& model_dir, const ColmapModel& model) {
  std::ostringstream cameras;
  cameras << "# Camera list with one line of data per camera:\n"
          << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
          << "# Number of cameras: " << model.cameras.size() << "\n";
  for (const ColmapCamera& c : model.cameras) {
    cameras << c.id << ' ' << camera_model_name(c.camera.model) << ' ' << c.camera.width << ' ' << c.camera.height;
    for (double p : c.camera.colmap_params()) cameras << ' ' << number(p);
    cameras << '\n';
  }
  std::ostringstream images;
  images << "# Image list with two lines of data per image:\n"
         << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
         << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
         << "# Number of images: " << model.images.size() << "\n";
  for (const ColmapImage& im : model.images) {
    images << im.id;
    for (int i = 0; i < 4; ++i) images << ' ' << number(im.qvec[i]);
    for (int i = 0; i < 3; ++i) images << ' ' << number(im.tvec[i]);
    images << ' ' << im.camera_id << ' ' << im.name << "\n\n";  // empty POINTS2D line
  }
  std::ostringstream points;
  points << "# 3D point list with one line of data per point:\n"
         << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
         << "# Number of points: " << model.points.size() << "\n";
  for (std::size_t i = 0; i < model.points.size(); ++i) {
    const Eigen::Vector3d& p = model.points[i];
    points << i + 1 << ' ' << number(p.x()) << ' ' << number(p.y()) << ' ' << number(p.z()) << " 0 0 0 -1";
    if (i < model.point_image_ids.size())
      for (const int image_id : model.point_image_ids[i]) points << ' ' << image_id << " -1";
    points << '\n';
  }
  write_text_atomically(model_dir / "cameras.txt", cameras.str());
  write_text_atomically(model_dir / "images.txt", images.str());
  write_text_atomically(model_dir / "points3D.txt", points.str());
}

}  // namespace adf::detail
