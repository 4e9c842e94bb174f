// The project's only CGAL translation unit (Surface_mesh + PMP take ~20 s to compile).
#include "adf/geometry/mesh_cleanup.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "adf/core/error.h"

namespace adf {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using FaceIndex = Mesh::Face_index;
using SourceMap = Mesh::Property_map<VertexIndex, int>;

// Copies `in` into `out`; source[v] is the index in `in` of vertex v. Returns the number of
// triangles dropped for repeating a vertex index.
std::size_t to_surface_mesh(const TriangleMesh& in, Mesh& out, SourceMap& source) {
  out.reserve(static_cast<Mesh::size_type>(in.num_vertices()), static_cast<Mesh::size_type>(3 * in.num_triangles()),
              static_cast<Mesh::size_type>(in.num_triangles()));
  auto add_vertex = [&](int i) {
    const Eigen::Vector3f& p = in.vertices[static_cast<std::size_t>(i)];
    const VertexIndex v = out.add_vertex(Point(p.x(), p.y(), p.z()));
    source[v] = i;
    return v;
  };
  for (std::size_t i = 0; i < in.num_vertices(); ++i) add_vertex(static_cast<int>(i));
  std::size_t repeated = 0;
  for (const Eigen::Vector3i& tri : in.triangles) {
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      ++repeated;
      continue;
    }
    const FaceIndex f = out.add_face(VertexIndex(static_cast<Mesh::size_type>(tri[0])),
                                     VertexIndex(static_cast<Mesh::size_type>(tri[1])),
                                     VertexIndex(static_cast<Mesh::size_type>(tri[2])));
    if (f != Mesh::null_face()) continue;
    out.add_face(add_vertex(tri[0]), add_vertex(tri[1]), add_vertex(tri[2]));  // non-manifold: own copies
  }
  return repeated;
}

TriangleMesh to_triangle_mesh(const Mesh& mesh, const SourceMap& source, const TriangleMesh& in) {
  std::vector<int> new_index(mesh.num_vertices(), -1);
  for (const FaceIndex f : mesh.faces())
    for (const VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) new_index[v.idx()] = 0;
  TriangleMesh out;
  for (const VertexIndex v : mesh.vertices()) {
    if (new_index[v.idx()] < 0) continue;
    new_index[v.idx()] = static_cast<int>(out.vertices.size());
    const Point& p = mesh.point(v);
    out.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    if (in.has_colors()) out.colors.push_back(in.colors[static_cast<std::size_t>(source[v])]);
  }
  out.triangles.reserve(mesh.number_of_faces());
  for (const FaceIndex f : mesh.faces()) {
    Eigen::Vector3i tri;
    int corner = 0;
    for (const VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      ADF_CHECK(corner < 3, "cleanup_mesh: a face is not a triangle");
      tri[corner++] = new_index[v.idx()];
    }
    ADF_CHECK(corner == 3, "cleanup_mesh: a face is not a triangle");
    out.triangles.push_back(tri);
  }
  return out;
}

// Keeps the pieces allowed by the options; fills the component fields of `stats`.
void drop_small_components(Mesh& mesh, const CleanupOptions& options, CleanupStats& stats) {
  Mesh::Property_map<FaceIndex, std::size_t> component =
      mesh.add_property_map<FaceIndex, std::size_t>("f:component", 0).first;
  const std::size_t count = PMP::connected_components(mesh, component);
  stats.components_found = count;
  if (count == 0) return;
  std::vector<std::size_t> faces_of(count, 0);
  for (const FaceIndex f : mesh.faces()) ++faces_of[component[f]];

  std::vector<std::size_t> by_size(count);
  std::iota(by_size.begin(), by_size.end(), std::size_t{0});
  std::stable_sort(by_size.begin(), by_size.end(), [&](std::size_t a, std::size_t b) { return faces_of[a] > faces_of[b]; });
  const double min_faces = options.min_component_fraction * static_cast<double>(faces_of[by_size[0]]);
  std::vector<std::size_t> kept;
  for (std::size_t rank = 0; rank < count; ++rank) {
    const std::size_t c = by_size[rank];
    const bool big_enough = static_cast<double>(faces_of[c]) >= min_faces;
    const bool within_limit = options.keep_largest <= 0 || rank < static_cast<std::size_t>(options.keep_largest);
    if (big_enough && within_limit) {
      kept.push_back(c);
    } else {
      ++stats.components_removed;
      stats.faces_removed_with_components += faces_of[c];
    }
  }
  if (stats.components_removed > 0) {
    PMP::keep_connected_components(mesh, kept, component);
    mesh.collect_garbage();
  }
  mesh.remove_property_map(component);
}

}  // namespace

void CleanupOptions::check() const {
  if (!(min_component_fraction >= 0.0 && min_component_fraction <= 1.0))
    throw_input_error("mesh cleanup options", "min_component_fraction",
                      "expected a fraction in [0, 1], got " + std::to_string(min_component_fraction));
  if (keep_largest < 0)
    throw_input_error("mesh cleanup options", "keep_largest",
                      "expected >= 0 (0 = no limit), got " + std::to_string(keep_largest));
}

TriangleMesh cleanup_mesh(const TriangleMesh& in, const CleanupOptions& options, CleanupStats* stats_out) {
  options.check();
  in.check_valid();
  CleanupStats stats;
  Mesh mesh;
  SourceMap source = mesh.add_property_map<VertexIndex, int>("v:source", -1).first;
  stats.degenerate_faces_removed = to_surface_mesh(in, mesh, source);

  if (options.remove_degenerate) {
    const std::size_t before = mesh.number_of_faces();
    // Undocumented in CGAL 5.5 (documented from 6.0), but present and used by PMP's own repair
    // tools; it collapses needles and flips caps so that the mesh stays valid.
    PMP::remove_degenerate_faces(mesh);
    mesh.collect_garbage();  // connected_components() needs contiguous face indices
    stats.degenerate_faces_removed += before - mesh.number_of_faces();
  }
  drop_small_components(mesh, options, stats);
  if (stats_out) *stats_out = stats;
  return to_triangle_mesh(mesh, source, in);
}

}  // namespace adf
