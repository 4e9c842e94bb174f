#include "adf/field/occupancy_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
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

// Loads a grid whose occupied cells are `cells`, in place (one grid object reused across cases
// also checks that a load replaces the distances).
void load_cells(OccupancyGrid& grid, const std::vector<Eigen::Vector3i>& cells) {
  std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
  for (const Eigen::Vector3i& c : cells) values[static_cast<std::size_t>(grid.cell_index(c.x(), c.y(), c.z()))] = 1.0f;
  grid.load_with_threshold(values, 1, 0.5f, "test grid");
}

std::vector<Eigen::Vector3i> random_cells(int res, double density, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3i> cells;
  for (int i = 0; i < res; ++i)
    for (int j = 0; j < res; ++j)
      for (int k = 0; k < res; ++k)
        if (u(rng) < density) cells.emplace_back(i, j, k);
  return cells;
}

// Brute force from the occupied cells themselves: min over them of the Chebyshev distance
// between blocks, capped.
int brute_block_distance(const Eigen::Vector3i& cell, const std::vector<Eigen::Vector3i>& occupied) {
  constexpr int kB = OccupancyGrid::kBlock;
  int best = OccupancyGrid::kMaxBlockDistance;
  for (const Eigen::Vector3i& o : occupied) {
    int d = 0;
    for (int a = 0; a < 3; ++a) d = std::max(d, std::abs(cell[a] / kB - o[a] / kB));
    best = std::min(best, d);
  }
  return best;
}

TEST(OccupancyGrid, BlockDistanceIsTheBruteForceChebyshevDistance) {
  struct Case {
    int resolution;
    double density;  // fraction of occupied cells
  };
  // 10 and 22 cells: 3 and 6 blocks, the last one cut; 130 cells: 33 blocks (last one cut at 2
  // cells), enough for distances to reach the cap of 15.
  const Case cases[] = {{10, 0.0}, {10, 0.002}, {10, 0.02},  {22, 0.0},    {22, 3e-4},
                        {22, 3e-3}, {22, 0.05},  {130, 0.0}, {130, 2e-6}, {130, 2e-5}};
  for (const Case& c : cases) {
    OccupancyGridOptions options;
    options.resolution = c.resolution;
    OccupancyGrid grid(options);
    const int res = c.resolution;
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      const std::vector<Eigen::Vector3i> occupied =
          random_cells(res, c.density, seed * 7919u + static_cast<std::uint32_t>(res));
      load_cells(grid, occupied);
      ASSERT_EQ(grid.occupied_count(), static_cast<std::int64_t>(occupied.size()));
      int n_capped = 0;
      // Every cell of the small grids; one cell a block (a varying one) of the large grid.
      const int stride = res > 32 ? OccupancyGrid::kBlock : 1;
      for (int i = 0; i < res; i += stride)
        for (int j = 0; j < res; j += stride)
          for (int k = 0; k < res; k += stride) {
            const int off = stride == 1 ? 0 : (i + 2 * j + 3 * k) % stride;
            const Eigen::Vector3i cell(std::min(i + off, res - 1), std::min(j + (off + 1) % stride, res - 1),
                                       std::min(k + (off + 2) % stride, res - 1));
            const int expected = brute_block_distance(cell, occupied);
            n_capped += expected == OccupancyGrid::kMaxBlockDistance;
            ASSERT_EQ(grid.empty_block_radius(cell) + 1, expected)
                << "resolution " << res << " density " << c.density << " seed " << seed << " cell "
                << cell.transpose();
            ASSERT_EQ(grid.block_occupied(cell), expected == 0);
          }
      if (res == 130 && c.density < 1e-5) {
        EXPECT_GT(n_capped, 0);  // the cap itself was exercised
      }
    }
  }
}

TEST(OccupancyGrid, EmptyBlockRadiusBoxHoldsNoOccupiedCell) {
  // The contract the ray marcher relies on, in cells: the box of blocks [b - r, b + r] (cut at
  // the grid's edges) is empty, and (below the cap) the box one block larger is not.
  OccupancyGridOptions options;
  options.resolution = 70;  // 18 blocks, the last one cut at 2 cells
  OccupancyGrid grid(options);
  const int res = options.resolution;
  constexpr int kB = OccupancyGrid::kBlock;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> any_cell(0, res - 1);
  for (const double density : {0.0, 1e-5, 1e-4, 1e-3}) {
    load_cells(grid, random_cells(res, density, 5u));
    const auto box_has_occupied = [&](const Eigen::Vector3i& cell, int r) {
      Eigen::Vector3i lo, hi;
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(cell[a] / kB - r, 0) * kB;
        hi[a] = std::min((cell[a] / kB + r + 1) * kB, res);
      }
      for (int i = lo.x(); i < hi.x(); ++i)
        for (int j = lo.y(); j < hi.y(); ++j)
          for (int k = lo.z(); k < hi.z(); ++k)
            if (grid.occupied(Eigen::Vector3i(i, j, k))) return true;
      return false;
    };
    for (int n = 0; n < 200; ++n) {
      const Eigen::Vector3i cell(any_cell(rng), any_cell(rng), any_cell(rng));
      const int r = grid.empty_block_radius(cell);
      ASSERT_GE(r, -1);
      ASSERT_LT(r, OccupancyGrid::kMaxBlockDistance);
      ASSERT_EQ(r < 0, grid.block_occupied(cell));
      if (r >= 0) {
        EXPECT_FALSE(box_has_occupied(cell, r)) << cell.transpose() << " r " << r;
      }
      if (r + 1 < OccupancyGrid::kMaxBlockDistance) {
        EXPECT_TRUE(box_has_occupied(cell, r + 1)) << cell.transpose() << " r " << r;
      }
    }
  }
  // A fresh grid is fully occupied: no empty box anywhere.
  const OccupancyGrid fresh(options);
  EXPECT_EQ(fresh.empty_block_radius(Eigen::Vector3i(0, 0, 0)), -1);
  EXPECT_EQ(fresh.empty_block_radius(Eigen::Vector3i(res - 1, 33, 7)), -1);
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
