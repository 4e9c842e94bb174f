#pragma once
// Mesh decimation by quadric-error halfedge collapses (OpenMesh's Decimater with ModQuadricT,
// kept in mesh_decimate.cpp). Collapses that would rotate a face normal by more than
// max_normal_deviation_deg are refused (ModNormalFlippingT), as are collapses that would break
// the topology (OpenMesh's link condition), so a closed manifold input stays closed and
// manifold. Surviving vertices keep their positions and colours (a halfedge collapse moves no
// vertex), so every output vertex is an input vertex.
#include <cstddef>

#include "adf/geometry/triangle_mesh.h"

namespace adf {

struct DecimateOptions {
  std::size_t target_faces = 0;            // > 0: stop at this many faces (or when no collapse is allowed)
  double max_normal_deviation_deg = 60.0;  // in (0, 180]

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

// Returns `mesh` unchanged when it already has at most target_faces faces. The result may keep
// more faces than the target when the remaining collapses are all refused. Triangles OpenMesh
// cannot add (non-manifold) are kept on their own copies of their vertices.
TriangleMesh decimate_mesh(const TriangleMesh& mesh, const DecimateOptions& options);

}  // namespace adf
