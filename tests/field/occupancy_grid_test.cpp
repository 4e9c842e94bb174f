#include "adf/field/occupancy_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include "adf/core/error.h"

namespace adf::field {
namespace {

// sigma = 100 inside the ball of radius r around c (working frame), 0 outside.
DensityFn sphere_density(const Eigen::Vector3f& c, float r) {
  return [c, r](const float* x, int n, float* sigma) {
    for (int i = 0; i < n; ++i)
      sigma[i] = (Eigen::Vector3f(x + 3 * i) - c).norm() < r ? 100.0f : 0.0f;
  };
}

// Cells of the identity region are working-frame boxes: exact ball/box tests.
struct CellVsBall {
  bool intersects, center_inside, all_inside;
};
CellVsBall classify(const OccupancyGrid& grid, const Eigen::Vector3i& cell, const Eigen::Vector3f& c, float r) {
  const float h = grid.cell_size_contracted();
  const Eigen::Vector3f lo = grid.cell_min_contracted(cell);
  const Eigen::Vector3f hi = (lo.array() + h).matrix();
  const Eigen::Vector3f nearest = c.cwiseMax(lo).cwiseMin(hi);
  const Eigen::Vector3f far = (c - lo).cwiseAbs().cwiseMax((c - hi).cwiseAbs());
  return {(nearest - c).norm() < r, (0.5f * (lo + hi) - c).norm() < r, far.norm() < r};
}

TEST(OccupancyGrid, FreshGridIsFullyOccupied) {
  OccupancyGridOptions options;
  options.resolution = 16;
  const OccupancyGrid grid(options);
  EXPECT_EQ(grid.occupied_count(), grid.n_cells());
}

TEST(OccupancyGrid, SphereDensityMarksTheCellsItIntersects) {
  OccupancyGridOptions options;
  options.resolution = 64;
  options.warmup_updates = 32;
  OccupancyGrid grid(options);
  const Eigen::Vector3f c(0.1f, -0.2f, 0.05f);
  const float r = 0.45f;
  std::atomic<int> max_batch{0};
  const DensityFn sphere = sphere_density(c, r);
  const DensityFn density = [&](const float* x, int n, float* sigma) {
    int seen = max_batch.load();
    while (n > seen && !max_batch.compare_exchange_weak(seen, n)) {}
    sphere(x, n, sigma);
  };
  for (int k = 0; k < 32; ++k) grid.update(density);
  EXPECT_LE(max_batch.load(), options.batch_size);

  int n_intersect = 0, n_center = 0, n_occupied_inside = 0;
  for (int ix = 0; ix < 64; ++ix)
    for (int iy = 0; iy < 64; ++iy)
      for (int iz = 0; iz < 64; ++iz) {
        const Eigen::Vector3i cell(ix, iy, iz);
        const bool occ = grid.occupied(cell);
        if (std::abs(ix - 31.5) > 16 || std::abs(iy - 31.5) > 16 || std::abs(iz - 31.5) > 16) {
          EXPECT_FALSE(occ);  // the outer shell holds no density
          continue;
        }
        const CellVsBall cls = classify(grid, cell, c, r);
        n_intersect += cls.intersects;
        n_center += cls.center_inside;
        n_occupied_inside += occ;
        // Zero density outside the ball: an occupied cell must intersect it.
        EXPECT_TRUE(!occ || cls.intersects) << cell.transpose();
        // Every jitter point of a cell inside the ball sees density.
        EXPECT_TRUE(occ || !cls.all_inside) << cell.transpose();
        // A cell whose centre is inside has >= ~40% of its volume inside (a plane through the
        // centre halves a cube; the ball's curvature at r = 7 cells removes little): 32
        // independent jitters all miss with probability < 0.6^32 = 8e-8, over ~1500 such cells.
        EXPECT_TRUE(occ || !cls.center_inside) << cell.transpose();
      }
  EXPECT_GE(n_occupied_inside, n_center);
  EXPECT_LE(n_occupied_inside, n_intersect);
}

TEST(OccupancyGrid, BackgroundIsJudgedByOpticalThickness) {
  // A dense unit box (sigma = 1e4, tau = 34) makes the mean large, so the threshold is the
  // absolute density_threshold = 0.01. A far layer with sigma = 0.005 (below 0.01 as a density)
  // has tau = 0.005 * 0.0034 * m^2 >= 0.017 for |x|_inf >= 32, the last cell layer of a 128 grid
  // (u >= 2 - 1/32): it must be occupied, and the empty shell between must not.
  OccupancyGridOptions options;
  options.warmup_updates = 2;
  OccupancyGrid grid(options);
  const DensityFn density = [](const float* x, int n, float* sigma) {
    for (int i = 0; i < n; ++i) {
      const float m = inf_norm(Eigen::Vector3f(x + 3 * i));
      sigma[i] = m <= 1.0f ? 1e4f : (m >= 32.0f ? 0.005f : 0.0f);
    }
  };
  for (int k = 0; k < 2; ++k) grid.update(density);
  EXPECT_FLOAT_EQ(grid.threshold(), options.density_threshold);
  EXPECT_TRUE(grid.occupied_work(Eigen::Vector3f(100.0f, 3.0f, -5.0f)));
  EXPECT_TRUE(grid.occupied_work(Eigen::Vector3f(-3.0f, -500.0f, 40.0f)));
  EXPECT_TRUE(grid.occupied_work(Eigen::Vector3f(0.2f, 0.1f, -0.5f)));
  EXPECT_FALSE(grid.occupied_work(Eigen::Vector3f(20.0f, 0.0f, 0.0f)));
  EXPECT_FALSE(grid.occupied_work(Eigen::Vector3f(-2.0f, 1.5f, 0.0f)));
}

TEST(OccupancyGrid, DeterministicAndRestorable) {
  OccupancyGridOptions options;
  options.resolution = 32;
  options.warmup_updates = 2;
  const DensityFn density = sphere_density(Eigen::Vector3f(0.3f, 0.0f, 0.0f), 0.3f);
  OccupancyGrid a(options), b(options);
  for (int k = 0; k < 5; ++k) {  // 2 full updates, then subset updates
    a.update(density);
    b.update(density);
  }
  EXPECT_EQ(a.values(), b.values());
  EXPECT_EQ(a.bits(), b.bits());
  EXPECT_GT(a.occupied_count(), 0);

  OccupancyGridOptions other = options;
  other.seed = 99;
  OccupancyGrid c(other);
  for (int k = 0; k < 5; ++k) c.update(density);
  EXPECT_NE(a.values(), c.values());  // different jitter, different sampled cells

  OccupancyGrid restored(options);
  restored.load(a.values(), a.update_count(), "checkpoint.bin");
  EXPECT_EQ(restored.bits(), a.bits());
  EXPECT_EQ(restored.threshold(), a.threshold());
  EXPECT_THROW(restored.load(std::vector<float>(10, 0.0f), 1, "checkpoint.bin"), InputError);
}

TEST(OccupancyGrid, BlocksAreOccupiedWhenAnyOfTheirCellsIs) {
  // 22 cells a side: blocks of 4, the last one cut to 2 at the grid's edge.
  OccupancyGridOptions options;
  options.resolution = 22;
  OccupancyGrid grid(options);
  const int res = grid.resolution();
  std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
  for (const std::int64_t c : {std::int64_t{0}, std::int64_t{777}, std::int64_t{5000}, grid.cell_index(21, 21, 21), grid.cell_index(3, 20, 9)})
    values[static_cast<std::size_t>(c)] = 1.0f;
  grid.load_with_threshold(values, 1, 0.5f, "test grid");
  for (int i = 0; i < res; ++i)
    for (int j = 0; j < res; ++j)
      for (int k = 0; k < res; ++k) {
        bool any = false;
        const int bi = i / 4 * 4, bj = j / 4 * 4, bk = k / 4 * 4;
        for (int a = bi; a < std::min(bi + 4, res); ++a)
          for (int b = bj; b < std::min(bj + 4, res); ++b)
            for (int c = bk; c < std::min(bk + 4, res); ++c) any = any || grid.occupied(Eigen::Vector3i(a, b, c));
        ASSERT_EQ(grid.block_occupied(Eigen::Vector3i(i, j, k)), any) << i << " " << j << " " << k;
      }
}

TEST(OccupancyGrid, OptionsAreChecked) {
  OccupancyGridOptions options;
  options.resolution = 3;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.decay = 1.5f;
  EXPECT_THROW(options.check(), InputError);
}

}  // namespace
}  // namespace adf::field
