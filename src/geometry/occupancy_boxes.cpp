#include "adf/geometry/occupancy_boxes.h"

#include <algorithm>
#include <vector>

#include "adf/field/contraction.h"
#include "adf/geometry/triangle_mesh.h"

namespace adf {
namespace {

constexpr int kBlock = field::OccupancyGrid::kBlock;

// 8 corners and 12 triangles of the box [lo, hi] (outward winding does not matter: the scene
// reports hits from both sides).
void add_cube(TriangleMesh& mesh, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (int c = 0; c < 8; ++c)
    mesh.vertices.emplace_back((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
  static constexpr int kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& f : kFaces) {
    mesh.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    mesh.triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
  }
}

bool inside_identity_box(const Eigen::Vector3f& p) { return p.cwiseAbs().maxCoeff() <= 1.0f; }

}  // namespace

OccupancyBoxes::OccupancyBoxes(const field::OccupancyGrid& grid) : grid_(&grid) {
  const float h = grid.cell_size_contracted();
  eps_ = 1e-3f * h;
  const int res = grid.resolution();
  const int boxes = (res + kBlock - 1) / kBlock;
  // Boxes whose cells reach into [-1, 1]^3 (contracted = working coordinates there).
  const int b_lo = grid.cell_of_contracted(Eigen::Vector3f::Constant(-1.0f))[0] / kBlock;
  const int b_hi = std::min(boxes - 1, grid.cell_of_contracted(Eigen::Vector3f::Constant(1.0f))[0] / kBlock);
  TriangleMesh mesh;
  for (int i = b_lo; i <= b_hi; ++i)
    for (int j = b_lo; j <= b_hi; ++j)
      for (int k = b_lo; k <= b_hi; ++k) {
        const Eigen::Vector3i first(i * kBlock, j * kBlock, k * kBlock);
        if (!grid.block_occupied(first)) continue;
        const Eigen::Vector3i end = (first + Eigen::Vector3i::Constant(kBlock)).cwiseMin(res);
        const Eigen::Vector3f lo = first.cast<float>() * h - Eigen::Vector3f::Constant(field::kContractedHalfExtent + eps_);
        const Eigen::Vector3f hi = end.cast<float>() * h - Eigen::Vector3f::Constant(field::kContractedHalfExtent - eps_);
        add_cube(mesh, lo, hi);
        ++num_boxes_;
      }
  scene_ = std::make_unique<EmbreeScene>(mesh);
}

OccupancyBoxes::~OccupancyBoxes() = default;
OccupancyBoxes::OccupancyBoxes(OccupancyBoxes&&) noexcept = default;

bool OccupancyBoxes::end_point_near_occupied(const Eigen::Vector3f& p) const {
  // The blocks of the 8 corners p +- d: per axis the corner's cell is that of p - d or of p + d,
  // so when both lie in one block on every axis (all but points within d of a block face) one
  // lookup answers for all 8.
  const float d = 2.0f * eps_;
  const Eigen::Vector3i lo = grid_->cell_of_contracted(p - Eigen::Vector3f::Constant(d));
  const Eigen::Vector3i hi = grid_->cell_of_contracted(p + Eigen::Vector3f::Constant(d));
  if (lo / kBlock == hi / kBlock) return grid_->block_occupied(lo);
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3i cell((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    if (grid_->block_occupied(cell)) return true;
  }
  return false;
}

void OccupancyBoxes::may_touch_occupied(std::span<const MeshRay> segments, std::span<std::uint8_t> may) const {
  thread_local std::vector<MeshRay> cast;
  thread_local std::vector<std::size_t> owner;
  thread_local std::vector<std::uint8_t> hit;
  cast.clear(), owner.clear();
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const MeshRay& s = segments[i];
    may[i] = 1;
    if (!(s.t_far >= s.t_near)) {
      may[i] = 0;  // an empty segment touches nothing
      continue;
    }
    const Eigen::Vector3f a = s.origin + s.t_near * s.direction, b = s.origin + s.t_far * s.direction;
    if (!inside_identity_box(a) || !inside_identity_box(b)) continue;
    if (end_point_near_occupied(a) || end_point_near_occupied(b)) continue;
    cast.push_back(s);
    owner.push_back(i);
  }
  hit.resize(cast.size());
  scene_->occluded(std::span<const MeshRay>(cast), std::span<std::uint8_t>(hit));
  for (std::size_t r = 0; r < cast.size(); ++r) may[owner[r]] = hit[r];
}

}  // namespace adf
