#pragma once
// Cleanup of an extracted mesh (CGAL Polygon Mesh Processing, kept in mesh_cleanup.cpp):
//  1. degenerate triangles are removed: triangles repeating a vertex index are dropped, and
//     triangles whose corners coincide or are collinear are removed by CGAL's edge collapses
//     and flips, which keep the surrounding surface closed;
//  2. small disconnected pieces (floaters) are dropped: pieces are sets of triangles connected
//     through shared edges, and a piece survives when it has at least min_component_fraction
//     times the face count of the largest piece and (when keep_largest > 0) ranks among the
//     keep_largest biggest pieces.
// Vertex colours follow their vertices. Vertices no triangle uses are dropped. Triangles that
// would make the mesh non-manifold (a third triangle on an edge, an edge used twice in the same
// direction) are kept on their own copies of their vertices, which makes each one its own piece.
#include <cstddef>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

struct CleanupOptions {
  double min_component_fraction = 0.05;  // in [0, 1]; 0 keeps every piece
  int keep_largest = 0;                  // >= 0; 0 = no limit on the number of pieces
  bool remove_degenerate = true;

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

struct CleanupStats {
  std::size_t degenerate_faces_removed = 0;  // faces lost while removing degenerate triangles
  std::size_t components_found = 0;
  std::size_t components_removed = 0;
  std::size_t faces_removed_with_components = 0;
};

TriangleMesh cleanup_mesh(const TriangleMesh& mesh, const CleanupOptions& options = {},
                          CleanupStats* stats = nullptr);

}  // namespace adf
