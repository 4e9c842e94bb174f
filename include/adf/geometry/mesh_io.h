#pragma once
// Triangle meshes on disk: PLY (written binary little-endian, 8-bit vertex colours) and OBJ
// (vertex colours as the common "v x y z r g b" extension, which OpenMesh, MeshLab and Blender
// read). The format follows the file extension (.ply / .obj, case-insensitive).
#include <filesystem>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

// Writes atomically (a temporary name, then a rename). Colours are written when the mesh has
// them. Throws InputError for an unsupported extension or when the file cannot be written.
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh);

// Reads a PLY or OBJ mesh; polygons are split into triangle fans, vertex colours are kept when
// the file has them. Binary triangle PLYs as adf writes them are read directly in one pass
// (vertex and face order as stored); other files go through OpenMesh. Throws InputError naming
// the file when it is missing, unreadable, truncated or has an unsupported extension.
TriangleMesh read_mesh(const std::filesystem::path& path);

}  // namespace adf
