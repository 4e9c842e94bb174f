#include "ply_binary.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"

namespace adf {
namespace {

enum class Scalar { Float, UChar, Other };

Scalar scalar_type(const std::string& name) {
  if (name == "float" || name == "float32") return Scalar::Float;
  if (name == "uchar" || name == "uint8") return Scalar::UChar;
  return Scalar::Other;
}

bool is_int32(const std::string& name) { return name == "int" || name == "int32" || name == "uint" || name == "uint32"; }

// What the header says about the layout this reader handles.
struct Layout {
  std::int64_t vertices = -1, faces = -1;
  int vertex_bytes = 0;                       // bytes per vertex record
  int offset_x = -1, offset_y = -1, offset_z = -1;
  int offset_red = -1, offset_green = -1, offset_blue = -1;
  size_t body = 0;                            // first byte after end_header's newline
};

// Parses the header of buf; false when the layout is not the one handled here.
bool parse_header(const std::vector<std::uint8_t>& buf, Layout& layout) {
  const std::string_view text(reinterpret_cast<const char*>(buf.data()), buf.size());
  const size_t end = text.find("end_header");
  if (text.substr(0, 3) != "ply" || end == std::string_view::npos) return false;
  const size_t newline = text.find('\n', end);
  if (newline == std::string_view::npos) return false;
  layout.body = newline + 1;
  std::istringstream lines{std::string(text.substr(0, end))};
  std::string line, element;
  bool face_list_seen = false;
  while (std::getline(lines, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword.empty() || keyword == "ply" || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      std::string format;
      words >> format;
      if (format != "binary_little_endian") return false;
    } else if (keyword == "element") {
      std::int64_t count = -1;
      words >> element >> count;
      if (count < 0) return false;
      if (element == "vertex" && layout.vertices < 0) layout.vertices = count;
      else if (element == "face" && layout.faces < 0) layout.faces = count;
      else return false;
    } else if (keyword == "property") {
      std::string type;
      words >> type;
      if (element == "vertex") {
        std::string name;
        words >> name;
        const Scalar s = scalar_type(type);
        if (s == Scalar::Other) return false;
        const int at = layout.vertex_bytes;
        layout.vertex_bytes += s == Scalar::Float ? 4 : 1;
        int* slot = nullptr;
        if (s == Scalar::Float && name == "x") slot = &layout.offset_x;
        if (s == Scalar::Float && name == "y") slot = &layout.offset_y;
        if (s == Scalar::Float && name == "z") slot = &layout.offset_z;
        if (s == Scalar::UChar && name == "red") slot = &layout.offset_red;
        if (s == Scalar::UChar && name == "green") slot = &layout.offset_green;
        if (s == Scalar::UChar && name == "blue") slot = &layout.offset_blue;
        if (slot == nullptr || *slot >= 0) return false;  // unknown or repeated property
        *slot = at;
      } else if (element == "face") {
        std::string count_type, index_type, name;
        words >> count_type >> index_type >> name;
        if (type != "list" || face_list_seen || scalar_type(count_type) != Scalar::UChar || !is_int32(index_type) ||
            (name != "vertex_indices" && name != "vertex_index"))
          return false;
        face_list_seen = true;
      } else {
        return false;
      }
    } else {
      return false;
    }
  }
  const bool colours = layout.offset_red >= 0 || layout.offset_green >= 0 || layout.offset_blue >= 0;
  const bool all_colours = layout.offset_red >= 0 && layout.offset_green >= 0 && layout.offset_blue >= 0;
  return layout.vertices >= 0 && layout.faces >= 0 && (layout.faces == 0 || face_list_seen) && layout.offset_x >= 0 &&
         layout.offset_y >= 0 && layout.offset_z >= 0 && colours == all_colours;
}

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

std::optional<TriangleMesh> read_binary_ply_triangles(const std::filesystem::path& path) {
  if constexpr (std::endian::native != std::endian::little) return std::nullopt;
  const std::vector<std::uint8_t> buf = read_binary_file(path);
  Layout layout;
  if (!parse_header(buf, layout)) return std::nullopt;
  const std::string name = path.string();
  const auto vertex_bytes = static_cast<size_t>(layout.vertex_bytes);
  const auto n_vertices = static_cast<size_t>(layout.vertices);
  if (n_vertices > (buf.size() - layout.body) / std::max<size_t>(vertex_bytes, 1))
    throw_input_error(name, "vertex", "file is truncated (" + std::to_string(n_vertices) + " vertices declared)");
  TriangleMesh mesh;
  mesh.vertices.resize(n_vertices);
  const bool colours = layout.offset_red >= 0;
  if (colours) mesh.colors.resize(n_vertices);
  const std::uint8_t* p = buf.data() + layout.body;
  for (size_t i = 0; i < n_vertices; ++i, p += vertex_bytes) {
    mesh.vertices[i] = {load<float>(p + layout.offset_x), load<float>(p + layout.offset_y), load<float>(p + layout.offset_z)};
    if (colours)
      mesh.colors[i] = Eigen::Vector3f(p[layout.offset_red], p[layout.offset_green], p[layout.offset_blue]) / 255.0f;
  }
  const std::uint8_t* end = buf.data() + buf.size();
  const auto n_faces = static_cast<size_t>(layout.faces);
  if (n_faces > static_cast<size_t>(end - p) / 13)  // a triangle record is 1 + 3 * 4 bytes
    throw_input_error(name, "face", "file is truncated (" + std::to_string(n_faces) + " faces declared)");
  mesh.triangles.resize(n_faces);
  for (size_t f = 0; f < n_faces; ++f, p += 13) {
    if (p[0] != 3) return std::nullopt;  // a polygon: the general reader splits it
    const Eigen::Vector3i tri(load<std::int32_t>(p + 1), load<std::int32_t>(p + 5), load<std::int32_t>(p + 9));
    if (tri.minCoeff() < 0 || static_cast<size_t>(tri.maxCoeff()) >= n_vertices)
      throw_input_error(name, "face " + std::to_string(f),
                        "vertex index out of range (the file has " + std::to_string(n_vertices) + " vertices)");
    mesh.triangles[f] = tri;
  }
  return mesh;
}

}  // namespace adf
