#include "adf/geometry/mesh_decimate.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <string>
#include <vector>

#include "adf/core/error.h"

namespace adf {
namespace {

using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// Copies `in` into `out`; source[v] is the index in `in` of vertex v.
void to_openmesh(const TriangleMesh& in, OmMesh& out, const OpenMesh::VPropHandleT<int>& source) {
  out.reserve(in.num_vertices(), 3 * in.num_triangles(), in.num_triangles());
  auto add_vertex = [&](int i) {
    const Eigen::Vector3f& p = in.vertices[static_cast<std::size_t>(i)];
    const OmMesh::VertexHandle vh = out.add_vertex(OmMesh::Point(p.x(), p.y(), p.z()));
    out.property(source, vh) = i;
    return vh;
  };
  for (std::size_t i = 0; i < in.num_vertices(); ++i) add_vertex(static_cast<int>(i));
  for (const Eigen::Vector3i& tri : in.triangles) {
    const OmMesh::FaceHandle fh = out.add_face(out.vertex_handle(static_cast<unsigned>(tri[0])),
                                               out.vertex_handle(static_cast<unsigned>(tri[1])),
                                               out.vertex_handle(static_cast<unsigned>(tri[2])));
    if (fh.is_valid()) continue;
    out.add_face(add_vertex(tri[0]), add_vertex(tri[1]), add_vertex(tri[2]));
  }
}

TriangleMesh to_triangle_mesh(const OmMesh& mesh, const OpenMesh::VPropHandleT<int>& source, const TriangleMesh& in) {
  TriangleMesh out;
  std::vector<int> new_index(mesh.n_vertices(), -1);
  for (const OmMesh::VertexHandle vh : mesh.vertices()) {
    if (mesh.is_isolated(vh)) continue;
    new_index[static_cast<std::size_t>(vh.idx())] = static_cast<int>(out.vertices.size());
    const OmMesh::Point& p = mesh.point(vh);
    out.vertices.emplace_back(p[0], p[1], p[2]);
    if (in.has_colors()) out.colors.push_back(in.colors[static_cast<std::size_t>(mesh.property(source, vh))]);
  }
  out.triangles.reserve(mesh.n_faces());
  for (const OmMesh::FaceHandle fh : mesh.faces()) {
    Eigen::Vector3i tri;
    int corner = 0;
    for (const OmMesh::VertexHandle vh : mesh.fv_range(fh)) {
      ADF_CHECK(corner < 3, "decimate_mesh: a face is not a triangle");
      tri[corner++] = new_index[static_cast<std::size_t>(vh.idx())];
    }
    ADF_CHECK(corner == 3, "decimate_mesh: a face is not a triangle");
    out.triangles.push_back(tri);
  }
  return out;
}

}  // namespace

void DecimateOptions::check() const {
  if (target_faces == 0)
    throw_input_error("mesh decimation options", "target_faces", "expected a face count > 0");
  if (!(max_normal_deviation_deg > 0.0 && max_normal_deviation_deg <= 180.0))
    throw_input_error("mesh decimation options", "max_normal_deviation_deg",
                      "expected an angle in (0, 180] degrees, got " + std::to_string(max_normal_deviation_deg));
}

TriangleMesh decimate_mesh(const TriangleMesh& in, const DecimateOptions& options) {
  options.check();
  in.check_valid();
  if (in.num_triangles() <= options.target_faces) return in;

  OmMesh mesh;
  OpenMesh::VPropHandleT<int> source;
  mesh.add_property(source);
  to_openmesh(in, mesh, source);
  mesh.request_face_normals();  // ModNormalFlippingT reads them (and warns when it must add them)
  mesh.update_face_normals();
  // The decimater requests the status flags and releases them when destroyed; holding our own
  // reference keeps the deleted marks alive for garbage_collection() below.
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_face_status();
  {
    OpenMesh::Decimater::DecimaterT<OmMesh> decimater(mesh);
    OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
    OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle normal_flipping;
    decimater.add(quadric);
    decimater.add(normal_flipping);
    decimater.module(quadric).unset_max_err();  // the face budget alone decides when to stop
    decimater.module(normal_flipping).set_max_normal_deviation(options.max_normal_deviation_deg);
    const bool initialised = decimater.initialize();
    ADF_CHECK(initialised, "decimate_mesh: the OpenMesh decimater did not initialise");
    decimater.decimate_to_faces(0, options.target_faces);
  }
  mesh.garbage_collection();
  return to_triangle_mesh(mesh, source, in);
}

}  // namespace adf
