#include "adf/geometry/mesh_io.h"

// GCC 12 reports a false -Wmaybe-uninitialized inside OpenMesh's colour property (a value-
// initialised VectorT<unsigned char, 3>) when it is inlined here.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "ply_binary.h"

namespace adf {
namespace {

using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;  // float points, 8-bit RGB colours

enum class MeshFormat { Ply, Obj };

MeshFormat format_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".obj") return MeshFormat::Obj;
  throw_input_error(path.string(), "", "unsupported mesh extension '" + ext + "' (expected .ply or .obj)");
}

std::uint8_t to_byte(float c) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
}

// OpenMesh refuses faces that would make the mesh non-manifold; such faces are added on fresh
// copies of their vertices so that every triangle is written.
OmMesh to_openmesh(const TriangleMesh& mesh) {
  OmMesh om;
  if (mesh.has_colors()) om.request_vertex_colors();
  om.reserve(mesh.vertices.size(), mesh.triangles.size() * 3, mesh.triangles.size());
  auto add_vertex = [&](std::size_t i) {
    const Eigen::Vector3f& p = mesh.vertices[i];
    const OmMesh::VertexHandle vh = om.add_vertex(OmMesh::Point(p.x(), p.y(), p.z()));
    if (mesh.has_colors()) {
      const Eigen::Vector3f& c = mesh.colors[i];
      om.set_color(vh, OmMesh::Color(to_byte(c.x()), to_byte(c.y()), to_byte(c.z())));
    }
    return vh;
  };
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) add_vertex(i);
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    const OmMesh::FaceHandle fh =
        om.add_face(om.vertex_handle(static_cast<unsigned>(tri[0])), om.vertex_handle(static_cast<unsigned>(tri[1])),
                    om.vertex_handle(static_cast<unsigned>(tri[2])));
    if (fh.is_valid()) continue;
    om.add_face(add_vertex(static_cast<std::size_t>(tri[0])), add_vertex(static_cast<std::size_t>(tri[1])),
                add_vertex(static_cast<std::size_t>(tri[2])));
  }
  return om;
}

void write_ply(const std::filesystem::path& tmp_path, const std::filesystem::path& final_path,
               const TriangleMesh& mesh) {
  const OmMesh om = to_openmesh(mesh);
  OpenMesh::IO::Options options = OpenMesh::IO::Options::Binary | OpenMesh::IO::Options::LSB;
  if (mesh.has_colors()) options += OpenMesh::IO::Options::VertexColor;
  if (!OpenMesh::IO::write_mesh(om, tmp_path.string(), options))
    throw_input_error(final_path.string(), "", "cannot write the PLY mesh");
}

// OpenMesh 9's OBJ writer does not write vertex colours, so OBJ is written here, in the
// "v x y z r g b" form its reader (and MeshLab's) parses. %.9g keeps floats exact.
void write_obj(const std::filesystem::path& tmp_path, const std::filesystem::path& final_path,
               const TriangleMesh& mesh) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(tmp_path.c_str(), "wb"), &std::fclose);
  if (!file) throw_input_error(final_path.string(), "", "cannot open for writing");
  std::FILE* f = file.get();
  std::fprintf(f, "# adf mesh: %zu vertices, %zu triangles\n", mesh.vertices.size(), mesh.triangles.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& p = mesh.vertices[i];
    std::fprintf(f, "v %.9g %.9g %.9g", static_cast<double>(p.x()), static_cast<double>(p.y()),
                 static_cast<double>(p.z()));
    if (mesh.has_colors()) {
      const Eigen::Vector3f& c = mesh.colors[i];
      std::fprintf(f, " %.6f %.6f %.6f", static_cast<double>(c.x()), static_cast<double>(c.y()),
                   static_cast<double>(c.z()));
    }
    std::fputc('\n', f);
  }
  for (const Eigen::Vector3i& tri : mesh.triangles) std::fprintf(f, "f %d %d %d\n", tri[0] + 1, tri[1] + 1, tri[2] + 1);
  if (std::fflush(f) != 0 || std::ferror(f)) throw_input_error(final_path.string(), "", "write failed");
}

// OpenMesh reports the colour option as present whenever it was requested, so whether the file
// really carries vertex colours is read from the file itself: the PLY header's vertex element
// lists a "red" property, or the first OBJ vertex line has six or more numbers.
bool file_has_vertex_colors(const std::filesystem::path& path, MeshFormat format) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (format == MeshFormat::Ply) {
    bool in_vertex_element = false;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line == "end_header") break;
      std::istringstream words(line);
      std::string keyword, a, b, c;
      words >> keyword >> a >> b >> c;
      if (keyword == "element") in_vertex_element = (a == "vertex");
      if (keyword == "property" && in_vertex_element && (b == "red" || c == "red")) return true;
    }
    return false;
  }
  while (std::getline(in, line)) {
    if (line.size() < 2 || line[0] != 'v' || (line[1] != ' ' && line[1] != '\t')) continue;
    std::istringstream words(line.substr(1));
    int count = 0;
    double value = 0.0;
    while (words >> value) ++count;
    return count >= 6;
  }
  return false;
}

}  // namespace

void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh) {
  mesh.check_valid();
  const MeshFormat format = format_of(path);
  write_atomically(path, [&](const std::filesystem::path& tmp_path) {
    if (format == MeshFormat::Ply)
      write_ply(tmp_path, path, mesh);
    else
      write_obj(tmp_path, path, mesh);
  });
}

TriangleMesh read_mesh(const std::filesystem::path& path) {
  const MeshFormat format = format_of(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw_input_error(path.string(), "", "mesh file is missing (or not a regular file)");
  if (!std::ifstream(path, std::ios::binary)) throw_input_error(path.string(), "", "mesh file is unreadable");
  if (format == MeshFormat::Ply)
    if (std::optional<TriangleMesh> mesh = read_binary_ply_triangles(path)) return std::move(*mesh);
  const bool has_colors = file_has_vertex_colors(path, format);

  OmMesh om;
  OpenMesh::IO::Options options;
  if (has_colors) {
    om.request_vertex_colors();
    options += OpenMesh::IO::Options::VertexColor;
  }
  if (!OpenMesh::IO::read_mesh(om, path.string(), options))
    throw_input_error(path.string(), "", std::string("not a readable ") + (format == MeshFormat::Ply ? "PLY" : "OBJ") + " mesh");

  TriangleMesh mesh;
  mesh.vertices.reserve(om.n_vertices());
  for (const auto vh : om.vertices()) {
    const OmMesh::Point& p = om.point(vh);
    mesh.vertices.emplace_back(p[0], p[1], p[2]);
    if (has_colors) {
      const OmMesh::Color& c = om.color(vh);
      mesh.colors.emplace_back(Eigen::Vector3f(c[0], c[1], c[2]) / 255.0f);
    }
  }
  mesh.triangles.reserve(om.n_faces());
  for (const auto fh : om.faces()) {
    int corner[3];
    int k = 0;
    for (const auto vh : om.fv_range(fh)) {
      if (k < 3) corner[k] = vh.idx();
      ++k;
    }
    if (k == 3) mesh.triangles.emplace_back(corner[0], corner[1], corner[2]);
  }
  return mesh;
}

}  // namespace adf
