#include "adf/geometry/mesh_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "adf/core/error.h"
#include "geometry/test_meshes.h"
#include "support/test_support.h"

namespace adf {
namespace {

TriangleMesh coloured_test_mesh() {
  TriangleMesh mesh = test::make_uv_sphere({0.5f, -0.25f, 1.0f}, 0.75f, 8, 12);
  mesh.append(test::make_uv_sphere({-2.0f, 0.0f, 0.125f}, 0.3f, 5, 7));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) mesh.colors.emplace_back(unit(rng), unit(rng), unit(rng));
  return mesh;
}

void expect_same_mesh(const TriangleMesh& expected, const TriangleMesh& actual, bool with_colors) {
  ASSERT_EQ(actual.vertices.size(), expected.vertices.size());
  ASSERT_EQ(actual.triangles.size(), expected.triangles.size());
  for (std::size_t i = 0; i < expected.vertices.size(); ++i) {
    EXPECT_EQ(actual.vertices[i], expected.vertices[i]) << "vertex " << i;  // float32 / %.9g: exact
  }
  for (std::size_t i = 0; i < expected.triangles.size(); ++i) EXPECT_EQ(actual.triangles[i], expected.triangles[i]);
  ASSERT_EQ(actual.has_colors(), with_colors);
  for (std::size_t i = 0; with_colors && i < expected.colors.size(); ++i) {
    // 0.5 / 255 + 1e-6: colours are stored (PLY) or read back (OpenMesh's OBJ reader) as 8 bits.
    EXPECT_LE((actual.colors[i] - expected.colors[i]).cwiseAbs().maxCoeff(), 0.5f / 255.0f + 1e-6f) << "colour " << i;
  }
}

TEST(MeshIo, PlyRoundTripWithColours) {
  const auto dir = test::temp_dir("mesh");
  const TriangleMesh mesh = coloured_test_mesh();
  write_mesh(dir / "mesh.ply", mesh);
  expect_same_mesh(mesh, read_mesh(dir / "mesh.ply"), true);
  // Binary: the header says so.
  std::ifstream in(dir / "mesh.ply", std::ios::binary);
  std::string magic, format_line;
  std::getline(in, magic);
  std::getline(in, format_line);
  EXPECT_EQ(format_line.rfind("format binary_little_endian", 0), 0u) << format_line;
  // Only the final file remains (the temporary was renamed).
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(MeshIo, ObjRoundTripWithColours) {
  const auto dir = test::temp_dir("mesh");
  const TriangleMesh mesh = coloured_test_mesh();
  write_mesh(dir / "mesh.OBJ", mesh);
  expect_same_mesh(mesh, read_mesh(dir / "mesh.OBJ"), true);
}

TEST(MeshIo, RoundTripWithoutColours) {
  const auto dir = test::temp_dir("mesh");
  TriangleMesh mesh = coloured_test_mesh();
  mesh.colors.clear();
  for (const char* name : {"plain.ply", "plain.obj"}) {
    write_mesh(dir / name, mesh);
    expect_same_mesh(mesh, read_mesh(dir / name), false);
  }
}

TEST(MeshIo, NonManifoldFacesAreAllWritten) {
  // Three triangles on one edge: OpenMesh's half-edge mesh cannot hold them on shared vertices.
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const auto dir = test::temp_dir("mesh");
  write_mesh(dir / "fan.ply", mesh);
  const TriangleMesh back = read_mesh(dir / "fan.ply");
  ASSERT_EQ(back.triangles.size(), 3u);
  for (std::size_t f = 0; f < 3; ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(back.vertices[static_cast<std::size_t>(back.triangles[f][k])],
                mesh.vertices[static_cast<std::size_t>(mesh.triangles[f][k])]);
}

// A binary PLY as adf's writer lays it out, from raw bytes: float x, y, z per vertex and
// uchar-counted int index lists (any number per face).
void write_raw_ply(const std::filesystem::path& path, const std::vector<Eigen::Vector3f>& vertices,
                   const std::vector<std::vector<int>>& faces, std::size_t truncate_bytes = 0) {
  std::string data = "ply\nformat binary_little_endian 1.0\ncomment raw\nelement vertex " +
                     std::to_string(vertices.size()) + "\nproperty float x\nproperty float y\nproperty float z\n" +
                     "element face " + std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Eigen::Vector3f& v : vertices) data.append(reinterpret_cast<const char*>(v.data()), 12);
  for (const std::vector<int>& f : faces) {
    data.push_back(static_cast<char>(f.size()));
    data.append(reinterpret_cast<const char*>(f.data()), 4 * f.size());
  }
  data.resize(data.size() - truncate_bytes);
  std::ofstream(path, std::ios::binary) << data;
}

TEST(MeshIo, PlyReaderKeepsStoredOrderAndHandsPolygonsToOpenMesh) {
  const auto dir = test::temp_dir("mesh");
  const std::vector<Eigen::Vector3f> square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  // Triangles only: read as stored, including a face order OpenMesh would not reorder anyway.
  write_raw_ply(dir / "tris.ply", square, {{2, 3, 0}, {0, 1, 2}});
  const TriangleMesh tris = read_mesh(dir / "tris.ply");
  ASSERT_EQ(tris.triangles.size(), 2u);
  EXPECT_EQ(tris.triangles[0], Eigen::Vector3i(2, 3, 0));
  EXPECT_EQ(tris.vertices[2], Eigen::Vector3f(1, 1, 0));
  EXPECT_FALSE(tris.has_colors());
  // A quad: the direct reader declines, OpenMesh splits it into a fan of two triangles.
  write_raw_ply(dir / "quad.ply", square, {{0, 1, 2, 3}});
  EXPECT_EQ(read_mesh(dir / "quad.ply").triangles.size(), 2u);
  // ASCII: OpenMesh.
  std::ofstream(dir / "ascii.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(read_mesh(dir / "ascii.ply").triangles.size(), 1u);
}

TEST(MeshIo, TruncatedOrOutOfRangePlyIsInputErrorNamingIt) {
  const auto dir = test::temp_dir("mesh");
  const std::vector<Eigen::Vector3f> tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  write_raw_ply(dir / "short.ply", tri, {{0, 1, 2}}, 5);
  write_raw_ply(dir / "range.ply", tri, {{0, 1, 3}});
  for (const char* name : {"short.ply", "range.ply"}) {
    try {
      read_mesh(dir / name);
      FAIL() << "expected InputError for " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(MeshIo, MissingFileIsInputErrorNamingIt) {
  const auto dir = test::temp_dir("mesh");
  const auto path = dir / "absent.ply";
  try {
    read_mesh(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST(MeshIo, GarbageAndUnknownExtensionAreInputErrors) {
  const auto dir = test::temp_dir("mesh");
  {
    std::ofstream(dir / "bad.ply") << "this is not a ply file\n";
  }
  EXPECT_THROW(read_mesh(dir / "bad.ply"), InputError);
  EXPECT_THROW(read_mesh(dir / "mesh.stl"), InputError);
  EXPECT_THROW(write_mesh(dir / "mesh.stl", coloured_test_mesh()), InputError);
}

TEST(TriangleMesh, BoundsAndAppend) {
  TriangleMesh a;
  a.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  a.triangles = {{0, 1, 2}};
  TriangleMesh b = a;
  for (auto& v : b.vertices) v += Eigen::Vector3f(0, 0, 2);
  a.append(b);
  ASSERT_EQ(a.num_triangles(), 2u);
  EXPECT_EQ(a.triangles[1], Eigen::Vector3i(3, 4, 5));
  EXPECT_EQ(a.bounds().min(), Eigen::Vector3f(0, 0, 0));
  EXPECT_EQ(a.bounds().max(), Eigen::Vector3f(1, 1, 2));
  EXPECT_EQ(a.triangle_normal(1), Eigen::Vector3f(0, 0, 1));
  EXPECT_TRUE(TriangleMesh{}.bounds().isEmpty());
}

}  // namespace
}  // namespace adf
