#pragma once
// Private to mesh_io.cpp: a direct reader for the binary little-endian PLY layout that adf
// writes (and most tools write): one vertex element of float x, y, z with optional uchar red,
// green, blue, and one face element holding a uchar-counted list of int vertex indices, every
// face a triangle. It reads the file in one pass with no half-edge structure, so the 1.3
// million-triangle render mesh of a model loads in a fraction of OpenMesh's time.
#include <filesystem>
#include <optional>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

// The mesh, exactly as stored (vertex and face order kept); std::nullopt when the file is a
// PLY this reader does not handle (ASCII or big-endian, other properties or elements,
// polygons), for the caller's general reader. Throws InputError naming the file when it is
// truncated or a face indexes a missing vertex.
std::optional<TriangleMesh> read_binary_ply_triangles(const std::filesystem::path& path);

}  // namespace adf
