#include "adf/geometry/marching_cubes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "adf/core/error.h"

namespace adf {
namespace {

// Cube corner c sits at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1) from the cell's first sample.
// Edge e joins kEdgeCorners[e][0] (its lower end) to kEdgeCorners[e][1]; it runs along axis e / 4.
constexpr int kEdgeCorners[12][2] = {
    {0, 1}, {2, 3}, {4, 5}, {6, 7},  // along x
    {0, 2}, {1, 3}, {4, 6}, {5, 7},  // along y
    {0, 4}, {1, 5}, {2, 6}, {3, 7},  // along z
};

// The corners of each cube face, counter-clockwise seen from outside the cube.
constexpr int kFaceCorners[6][4] = {
    {0, 4, 6, 2},  // x = 0
    {1, 3, 7, 5},  // x = 1
    {0, 1, 5, 4},  // y = 0
    {2, 6, 7, 3},  // y = 1
    {0, 2, 3, 1},  // z = 0
    {4, 5, 7, 6},  // z = 1
};

// Vertex tokens 0..11 are cube edges; 12 + c is the centre of centres[c], a loop that no fan
// can triangulate without an edge along a cube face (see build_case_table).
struct CaseTriangles {
  int count = 0;
  std::array<std::array<std::uint8_t, 3>, 12> edges{};  // each triangle as three vertex tokens
  int centre_count = 0;
  std::array<std::array<std::int8_t, 12>, 2> centres{};  // loop edges, -1 terminated
};
using CaseTable = std::array<CaseTriangles, 256>;

Eigen::Vector3i corner_offset(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }

// The triangles of every inside/outside pattern (bit c of the case = corner c inside).
//
// On each face, walking its corners counter-clockwise (seen from outside the cube), a run of
// inside corners is entered through an "in" crossing and left through an "out" crossing. The
// contour segment of that run goes from its out crossing to its in crossing, so that the run
// lies on the segment's left; each run gets its own segment, which is what separates diagonal
// inside corners. Every crossed cube edge borders two faces that traverse it in opposite
// directions, so it starts exactly one segment and ends exactly one: the segments chain into
// closed loops on the cube's surface. Each loop is triangulated as a fan, reversed so that the
// triangles face the outside corners. The fan's apex is chosen so that no fan diagonal joins two
// vertices on a common cube face: such a diagonal would lie in the face and could coincide with
// an edge of the neighbouring cell (three or four triangles on one edge). A loop without such an
// apex (it visits an ambiguous face twice) is fanned around an extra vertex at its centre.
CaseTable build_case_table() {
  int edge_of[8][8];
  for (auto& row : edge_of) std::fill(std::begin(row), std::end(row), -1);
  for (int e = 0; e < 12; ++e) {
    edge_of[kEdgeCorners[e][0]][kEdgeCorners[e][1]] = e;
    edge_of[kEdgeCorners[e][1]][kEdgeCorners[e][0]] = e;
  }
  for (const auto& face : kFaceCorners) {  // each face really is counter-clockwise from outside
    const Eigen::Vector3i p0 = corner_offset(face[0]), p1 = corner_offset(face[1]), p2 = corner_offset(face[2]);
    const Eigen::Vector3i normal = (p1 - p0).cross(p2 - p1);
    const Eigen::Vector3i centre_to_face = 2 * p0 - Eigen::Vector3i::Ones();
    ADF_CHECK(normal.dot(centre_to_face) > 0, "marching cubes: a face's corners are not counter-clockwise");
  }

  std::array<int, 12> faces_of_edge{};  // bit f: the edge lies on face f
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < 4; ++i)
      faces_of_edge[static_cast<std::size_t>(edge_of[kFaceCorners[f][i]][kFaceCorners[f][(i + 1) % 4]])] |= 1 << f;

  CaseTable table;
  for (int mask = 0; mask < 256; ++mask) {
    auto inside = [&](int corner) { return ((mask >> corner) & 1) != 0; };
    std::array<int, 12> next;
    next.fill(-1);
    for (const auto& face : kFaceCorners) {
      for (int i = 0; i < 4; ++i) {
        if (!inside(face[i]) || inside(face[(i + 1) % 4])) continue;  // not an out crossing
        int j = i;
        while (inside(face[j])) j = (j + 3) % 4;  // back to the outside corner before the run
        const int from = edge_of[face[i]][face[(i + 1) % 4]];
        const int to = edge_of[face[j]][face[(j + 1) % 4]];
        ADF_CHECK(next[static_cast<std::size_t>(from)] == -1, "marching cubes: an edge starts two segments");
        next[static_cast<std::size_t>(from)] = to;
      }
    }
    CaseTriangles& out = table[static_cast<std::size_t>(mask)];
    std::array<bool, 12> used{};
    for (int start = 0; start < 12; ++start) {
      const bool crossed = inside(kEdgeCorners[start][0]) != inside(kEdgeCorners[start][1]);
      ADF_CHECK(crossed == (next[static_cast<std::size_t>(start)] >= 0),
                "marching cubes: a crossed edge without a contour segment");
      if (!crossed || used[static_cast<std::size_t>(start)]) continue;
      std::array<int, 12> loop{};
      int length = 0;
      for (int e = start; !used[static_cast<std::size_t>(e)]; e = next[static_cast<std::size_t>(e)]) {
        used[static_cast<std::size_t>(e)] = true;
        loop[static_cast<std::size_t>(length++)] = e;
      }
      ADF_CHECK(length >= 3 && loop[0] == start, "marching cubes: a contour loop does not close");
      auto at = [&](int t) { return loop[static_cast<std::size_t>(t % length)]; };
      auto emit = [&](int a, int b, int c) {
        ADF_CHECK(out.count < 12, "marching cubes: too many triangles in one cell");
        out.edges[static_cast<std::size_t>(out.count++)] = {static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b),
                                                            static_cast<std::uint8_t>(c)};
      };
      int apex = -1;
      for (int a = 0; a < length && apex < 0; ++a) {
        bool clean = true;
        for (int d = 2; d + 1 < length; ++d)
          if (faces_of_edge[static_cast<std::size_t>(at(a))] & faces_of_edge[static_cast<std::size_t>(at(a + d))]) clean = false;
        if (clean) apex = a;
      }
      if (apex >= 0) {
        for (int d = 1; d + 1 < length; ++d) emit(at(apex), at(apex + d + 1), at(apex + d));
      } else {
        ADF_CHECK(out.centre_count < 2, "marching cubes: too many centred loops in one cell");
        auto& centre = out.centres[static_cast<std::size_t>(out.centre_count)];
        centre.fill(-1);
        for (int t = 0; t < length; ++t) centre[static_cast<std::size_t>(t)] = static_cast<std::int8_t>(at(t));
        const int token = 12 + out.centre_count++;
        for (int t = 0; t < length; ++t) emit(token, at(t + 1), at(t));
      }
    }
  }
  return table;
}

const CaseTable& case_table() {
  static const CaseTable table = build_case_table();
  return table;
}

// Vertex ids of the lattice edges of one layer (x and y edges) or one slab (z edges); -1 = none yet.
struct EdgeVertexIds {
  std::vector<int> x_edges, y_edges;
  void reset(int nx, int ny) {
    x_edges.assign(static_cast<std::size_t>((nx - 1) * ny), -1);
    y_edges.assign(static_cast<std::size_t>(nx * (ny - 1)), -1);
  }
};

}  // namespace

TriangleMesh marching_cubes(const SampleLattice& lattice, float iso, const LayerFn& fill_layer) {
  const int nx = lattice.num_points.x(), ny = lattice.num_points.y(), nz = lattice.num_points.z();
  ADF_CHECK(nx >= 2 && ny >= 2 && nz >= 2, "marching_cubes: the lattice needs at least 2 samples per axis");
  ADF_CHECK((lattice.spacing.array() > 0.0f).all(), "marching_cubes: the lattice spacing must be positive");
  const CaseTable& table = case_table();

  const std::size_t layer_size = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  std::vector<float> below(layer_size), above(layer_size);
  EdgeVertexIds ids_below, ids_above;
  ids_below.reset(nx, ny);
  ids_above.reset(nx, ny);
  std::vector<int> z_edges(layer_size, -1);
  fill_layer(0, below);

  TriangleMesh mesh;
  for (int k = 0; k + 1 < nz; ++k) {
    fill_layer(k + 1, above);
    ids_above.reset(nx, ny);
    std::fill(z_edges.begin(), z_edges.end(), -1);
    const std::array<const float*, 2> layers = {below.data(), above.data()};
    const std::array<EdgeVertexIds*, 2> layer_ids = {&ids_below, &ids_above};

    for (int j = 0; j + 1 < ny; ++j) {
      for (int i = 0; i + 1 < nx; ++i) {
        std::array<float, 8> value;
        int mask = 0;
        for (int c = 0; c < 8; ++c) {
          const int ci = i + (c & 1), cj = j + ((c >> 1) & 1);
          value[static_cast<std::size_t>(c)] = layers[static_cast<std::size_t>(c >> 2)][ci + nx * cj];
          if (value[static_cast<std::size_t>(c)] > iso) mask |= 1 << c;
        }
        if (mask == 0 || mask == 255) continue;

        auto vertex_of_edge = [&](int e) {
          const int a = kEdgeCorners[e][0], b = kEdgeCorners[e][1], axis = e / 4;
          const int ai = i + (a & 1), aj = j + ((a >> 1) & 1), az = a >> 2;
          int* slot = nullptr;
          if (axis == 0) slot = &layer_ids[static_cast<std::size_t>(az)]->x_edges[static_cast<std::size_t>(ai + (nx - 1) * aj)];
          else if (axis == 1) slot = &layer_ids[static_cast<std::size_t>(az)]->y_edges[static_cast<std::size_t>(ai + nx * aj)];
          else slot = &z_edges[static_cast<std::size_t>(ai + nx * aj)];
          if (*slot >= 0) return *slot;

          const double va = value[static_cast<std::size_t>(a)], vb = value[static_cast<std::size_t>(b)];
          double t = (static_cast<double>(iso) - va) / (vb - va);
          if (!std::isfinite(t)) t = 0.5;  // a NaN or infinite sample: no meaningful interpolation
          t = std::clamp(t, static_cast<double>(kMinEdgeFraction), 1.0 - static_cast<double>(kMinEdgeFraction));
          Eigen::Vector3d index(ai, aj, k + az);
          index[axis] += t;
          const Eigen::Vector3d p = lattice.origin.cast<double>() + index.cwiseProduct(lattice.spacing.cast<double>());
          *slot = static_cast<int>(mesh.vertices.size());
          mesh.vertices.push_back(p.cast<float>());
          return *slot;
        };

        const CaseTriangles& tris = table[static_cast<std::size_t>(mask)];
        std::array<int, 2> centre_ids = {-1, -1};
        auto vertex_of_token = [&](int token) {
          if (token < 12) return vertex_of_edge(token);
          int& id = centre_ids[static_cast<std::size_t>(token - 12)];
          if (id < 0) {
            Eigen::Vector3f sum = Eigen::Vector3f::Zero();
            int n = 0;
            for (const std::int8_t e : tris.centres[static_cast<std::size_t>(token - 12)]) {
              if (e < 0) break;
              sum += mesh.vertices[static_cast<std::size_t>(vertex_of_edge(e))];
              ++n;
            }
            id = static_cast<int>(mesh.vertices.size());
            mesh.vertices.push_back(sum / static_cast<float>(n));
          }
          return id;
        };
        for (int t = 0; t < tris.count; ++t) {
          const auto& tokens = tris.edges[static_cast<std::size_t>(t)];
          mesh.triangles.emplace_back(vertex_of_token(tokens[0]), vertex_of_token(tokens[1]), vertex_of_token(tokens[2]));
        }
      }
    }
    std::swap(below, above);
    std::swap(ids_below, ids_above);
  }
  return mesh;
}

TriangleMesh marching_cubes(const ScalarGrid& grid, float iso) {
  const std::size_t layer_size = static_cast<std::size_t>(grid.lattice.points_per_layer());
  ADF_CHECK(grid.values.size() == static_cast<std::size_t>(grid.lattice.num_samples()),
            "marching_cubes: grid.values does not match the lattice");
  return marching_cubes(grid.lattice, iso, [&](int k, std::span<float> values) {
    const auto first = grid.values.begin() + static_cast<std::ptrdiff_t>(layer_size * static_cast<std::size_t>(k));
    std::copy(first, first + static_cast<std::ptrdiff_t>(layer_size), values.begin());
  });
}

}  // namespace adf
