#include "adf/geometry/occupancy_boxes.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "adf/field/ray_marcher.h"
#include "test_meshes.h"

namespace adf {
namespace {

using field::OccupancyGrid;

// Clusters of 2^3 occupied cells, in the box and in the shell.
OccupancyGrid cluster_grid(int res, int clusters, std::uint32_t seed) {
  field::OccupancyGridOptions options;
  options.resolution = res;
  OccupancyGrid grid(options);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.9f, 1.9f);
  std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
  for (int c = 0; c < clusters; ++c) {
    const Eigen::Vector3i cell = grid.cell_of_contracted(Eigen::Vector3f(u(rng), u(rng), u(rng)));
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3i n = (cell + Eigen::Vector3i(k & 1, (k >> 1) & 1, k >> 2)).cwiseMin(res - 1);
      values[static_cast<std::size_t>(grid.cell_index(n.x(), n.y(), n.z()))] = 1.0f;
    }
  }
  grid.load_with_threshold(values, 1, 0.5f, "test grid");
  return grid;
}

// Whether the marcher has an occupied sample in [t0, t1] (the exact answer the filter guards).
bool exact_occupied(const OccupancyGrid& grid, const MeshRay& s) {
  field::RayMarchCursor cursor{s.t_near, false, false};
  return field::march_ray_segment(s.origin, s.direction, s.t_far, 0.0f, &grid, field::SampleSpacing{}, 1, cursor,
                                  field::SampleSpan{}) > 0;
}

// Never cleared where a sample is occupied: random segments in the box, and grazing ones that
// run along block faces or start and end on them (where an unsafe cube test would slip through).
TEST(OccupancyBoxes, NeverClearsASegmentWithAnOccupiedSample) {
  for (const int res : {128, 256, 90}) {  // 90: the box faces are not block faces
    SCOPED_TRACE(res);
    // Finer grids get more clusters, so that segments still meet them often.
    const OccupancyGrid grid = cluster_grid(res, res == 256 ? 2400 : 600, static_cast<std::uint32_t>(7 + res));
    const OccupancyBoxes boxes(grid);
    ASSERT_GT(boxes.num_boxes(), 0);
    std::mt19937 rng(static_cast<std::uint32_t>(11 + res));
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const float block = OccupancyGrid::kBlock * grid.cell_size_contracted();
    std::vector<MeshRay> segments;
    for (int r = 0; r < 6000; ++r) {
      Eigen::Vector3f o = 0.95f * unit(rng) * test::random_unit(rng);
      Eigen::Vector3f d = test::random_unit(rng);
      if (r % 3 == 1) {  // on block faces, axis-aligned or diagonal in a face plane
        for (int a = 0; a < 3; ++a) o[a] = std::clamp(std::round(o[a] / block) * block, -0.99f, 0.99f);
        const int axis = r % 4;
        d = axis < 3 ? Eigen::Vector3f::Unit(axis) : Eigen::Vector3f(1.0f, 1.0f, 0.0f).normalized();
        if (unit(rng) < 0.5f) d = -d;
      }
      const float len = (r % 3 == 2 ? 0.05f : 1.5f) * unit(rng);
      MeshRay s{o, d, 0.0f, len};
      // Keep the segment in the box (the filter only clears those).
      while (!((o + s.t_far * d).cwiseAbs().maxCoeff() <= 1.0f)) s.t_far *= 0.5f;
      segments.push_back(s);
    }
    std::vector<std::uint8_t> may(segments.size());
    boxes.may_touch_occupied(segments, may);
    int occupied = 0, cleared = 0;
    for (std::size_t i = 0; i < segments.size(); ++i) {
      const bool exact = exact_occupied(grid, segments[i]);
      occupied += exact, cleared += may[i] == 0;
      if (exact) {
        EXPECT_EQ(may[i], 1) << "segment " << i;
      }
    }
    EXPECT_GT(occupied, 100);             // the clusters are met often enough to matter
    EXPECT_GT(cleared, static_cast<int>(segments.size()) / 4);  // and the filter clears real work
  }
}

TEST(OccupancyBoxes, FlagsSegmentsThatLeaveTheBoxAndClearsEmptyOnes) {
  const OccupancyGrid grid = cluster_grid(128, 0, 3);  // nothing occupied
  const OccupancyBoxes boxes(grid);
  EXPECT_EQ(boxes.num_boxes(), 0);
  const std::vector<MeshRay> segments = {
      {Eigen::Vector3f(0.0f, 0.0f, 0.0f), Eigen::Vector3f::UnitX(), 0.0f, 0.9f},   // inside: cleared
      {Eigen::Vector3f(0.0f, 0.0f, 0.0f), Eigen::Vector3f::UnitX(), 0.0f, 1.5f},   // leaves the box
      {Eigen::Vector3f(1.2f, 0.0f, 0.0f), -Eigen::Vector3f::UnitX(), 0.0f, 0.5f},  // starts outside
      {Eigen::Vector3f(0.0f, 0.0f, 0.0f), Eigen::Vector3f::UnitY(), 0.3f, 0.3f},   // a point
  };
  std::vector<std::uint8_t> may(segments.size());
  boxes.may_touch_occupied(segments, may);
  EXPECT_EQ(may, (std::vector<std::uint8_t>{0, 1, 1, 0}));
}

TEST(OccupancyBoxes, FlagsSegmentsThatStartOrEndInsideAnOccupiedBlock) {
  field::OccupancyGridOptions options;
  options.resolution = 128;
  OccupancyGrid grid(options);
  std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
  const Eigen::Vector3i cell = grid.cell_of_contracted(Eigen::Vector3f(0.3f, 0.3f, 0.3f));
  values[static_cast<std::size_t>(grid.cell_index(cell.x(), cell.y(), cell.z()))] = 1.0f;
  grid.load_with_threshold(values, 1, 0.5f, "one cell");
  const OccupancyBoxes boxes(grid);
  ASSERT_EQ(boxes.num_boxes(), 1);
  const Eigen::Vector3f c = grid.cell_min_contracted(cell) + Eigen::Vector3f::Constant(0.5f * grid.cell_size_contracted());
  const float tiny = 0.1f * grid.cell_size_contracted();
  const std::vector<MeshRay> segments = {
      {c, Eigen::Vector3f::UnitX(), 0.0f, tiny},                          // wholly inside the cell
      {c + Eigen::Vector3f(0.5f, 0.0f, 0.0f), -Eigen::Vector3f::UnitX(), 0.0f, 0.5f},  // ends in it
      {c, Eigen::Vector3f::UnitY(), 0.0f, 0.4f},                          // starts in it
      {c + Eigen::Vector3f(0.0f, 0.0f, -0.5f), Eigen::Vector3f::UnitZ(), 0.0f, 1.0f},  // crosses it
      {c + Eigen::Vector3f(0.0f, 0.3f, 0.0f), Eigen::Vector3f::UnitX(), 0.0f, 0.5f},   // passes far above
  };
  std::vector<std::uint8_t> may(segments.size());
  boxes.may_touch_occupied(segments, may);
  EXPECT_EQ(may, (std::vector<std::uint8_t>{1, 1, 1, 1, 0}));
}

}  // namespace
}  // namespace adf
