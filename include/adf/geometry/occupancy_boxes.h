#pragma once
// A conservative Embree filter for "does this segment pass through occupied space?": the
// occupied kBlock^3 blocks of an occupancy grid inside the identity box [-1, 1]^3, as slightly
// inflated cubes in one Embree scene. One ray cast answers for a whole segment where the grid's
// DDA (ray_marcher.h) walks cell by cell near surfaces: the hybrid renderer's front check asks
// it first, and only the segments it flags go on to the DDA filter and the exact walk. Measured
// on the 5-minute synth model, 640x480: it clears 67% of the front segments, the front check
// costs 0.015 + 0.018 s a view instead of 0.054 s (cubes of single cells clear 85% but take
// 2.9 s to build and 0.033 s a view; AO_occ queries end next to a surface, so blocks clear few).
//
// Guarantee (tested against the exact march): may_touch_occupied is false only when the segment
// lies inside the identity box and no point of it is in an occupied block, so no sample of the
// marcher in it can be occupied (occupied cells lie in occupied blocks). Why the cast is enough:
// each cube is the block inflated by eps = 1e-3 cell; when neither end point is within 2 eps of an
// occupied block (8 corner lookups each), a segment reaching a block must cross its inflated
// cube's surface, which Embree finds (robust scene; its float error ~1e-7 is far below eps, so a
// ray slipping past a cube's edge misses the block itself). Segments that leave the box are
// always flagged (the contracted shell is not linear in the working frame).
#include <cstdint>
#include <memory>
#include <span>

#include "adf/field/occupancy_grid.h"
#include "adf/geometry/embree_scene.h"

namespace adf {

class OccupancyBoxes {
 public:
  // The grid must outlive this object and not change afterwards.
  explicit OccupancyBoxes(const field::OccupancyGrid& grid);
  ~OccupancyBoxes();
  OccupancyBoxes(OccupancyBoxes&&) noexcept;
  OccupancyBoxes(const OccupancyBoxes&) = delete;
  OccupancyBoxes& operator=(const OccupancyBoxes&) = delete;

  // segments[i] (working frame: origin + t * direction for t in [t_near, t_far]): may[i] = 0
  // only when the segment provably touches no occupied block (see above), else 1.
  void may_touch_occupied(std::span<const MeshRay> segments, std::span<std::uint8_t> may) const;

  int num_boxes() const { return num_boxes_; }

 private:
  bool end_point_near_occupied(const Eigen::Vector3f& p) const;

  const field::OccupancyGrid* grid_;
  std::unique_ptr<EmbreeScene> scene_;
  int num_boxes_ = 0;
  float eps_ = 0.0f;  // cube inflation, working units
};

}  // namespace adf
