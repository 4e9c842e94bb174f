#include "adf/field/render_occupancy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "adf/core/error.h"
#include "adf/field/ray_marcher.h"

namespace adf::field {
namespace {

// Matter in the working frame (inside the identity box), sigma 50: a solid ball, and a sheet
// 0.004 thick, thinner than a fine cell (1/64), through the centres of one layer of fine cells
// (x index 170 of 256) so that only their centre points see it.
const Eigen::Vector3f kCentre(0.21f, -0.13f, 0.07f);
constexpr float kRadius = 0.3f;
constexpr float kSigma = 50.0f;
constexpr float kSheetX = (170.0f + 0.5f) * (4.0f / 256.0f) - 2.0f;
constexpr float kSheetHalfThickness = 0.002f;
constexpr float kSheetHalfSide = 0.2f;

bool in_sheet(const Eigen::Vector3f& x) {
  return std::abs(x.x() - kSheetX) < kSheetHalfThickness && std::abs(x.y()) < kSheetHalfSide &&
         std::abs(x.z()) < kSheetHalfSide;
}
float ball_sigma(const Eigen::Vector3f& x) {
  return (x - kCentre).norm() < kRadius || in_sheet(x) ? kSigma : 0.0f;
}

DensityFn ball_density() {
  return [](const float* x, int n, float* sigma) {
    for (int i = 0; i < n; ++i) sigma[i] = ball_sigma(Eigen::Vector3f(x[3 * i], x[3 * i + 1], x[3 * i + 2]));
  };
}

// The trained-grid stand-in: 128^3 cells, value 1 where a cell meets the ball (or lies beyond
// the box: a background the refinement must keep as it is), 0 elsewhere.
OccupancyGrid coarse_grid() {
  OccupancyGrid grid;
  const int res = grid.resolution();
  const float h = grid.cell_size_contracted();
  std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
  for (int i = 0; i < res; ++i)
    for (int j = 0; j < res; ++j)
      for (int k = 0; k < res; ++k) {
        const Eigen::Vector3f lo = grid.cell_min_contracted(Eigen::Vector3i(i, j, k));
        const Eigen::Vector3f nearest = kCentre.cwiseMax(lo).cwiseMin((lo.array() + h).matrix());
        const bool background = (i + j + k) % 7 == 0 && (lo.array().abs() >= 1.0f).any();
        const bool sheet = lo.x() <= kSheetX && lo.x() + h > kSheetX && lo.y() < kSheetHalfSide &&
                           lo.y() + h > -kSheetHalfSide && lo.z() < kSheetHalfSide && lo.z() + h > -kSheetHalfSide;
        if ((nearest - kCentre).norm() < kRadius || background || sheet)
          values[static_cast<std::size_t>(grid.cell_index(i, j, k))] = 1.0f;
      }
  grid.load_with_threshold(values, 1, 0.01f, "test grid");  // the default threshold: sigma 50 is tau 0.17
  return grid;
}

TEST(RenderOccupancy, FineCellsFollowTheirNinePointsInsideTheBoxAndTheirParentBeyond) {
  const OccupancyGrid coarse = coarse_grid();
  const OccupancyGrid fine = refine_occupancy_grid(coarse, ball_density(), 2);
  ASSERT_EQ(fine.resolution(), 256);
  EXPECT_EQ(fine.threshold(), coarse.threshold());
  const int res = fine.resolution();
  const float h = fine.cell_size_contracted();
  std::int64_t coarse_box = 0, fine_box = 0, sheet_cells = 0;
  for (int i = 0; i < res; ++i)
    for (int j = 0; j < res; ++j)
      for (int k = 0; k < res; ++k) {
        const Eigen::Vector3i cell(i, j, k);
        const bool parent = coarse.occupied(Eigen::Vector3i(i / 2, j / 2, k / 2));
        const bool in_box = cell.minCoeff() >= 64 && cell.maxCoeff() < 192;
        if (!in_box) {
          ASSERT_EQ(fine.occupied(cell), parent) << i << " " << j << " " << k;
          continue;
        }
        if (!parent) {
          ASSERT_FALSE(fine.occupied(cell));
          continue;
        }
        const Eigen::Vector3f lo = fine.cell_min_contracted(cell);  // = working frame in the box
        bool any = ball_sigma(lo + Eigen::Vector3f::Constant(0.5f * h)) > 0.0f;
        for (int c = 0; c < 8; ++c)
          any = any || ball_sigma(lo + h * Eigen::Vector3f(c & 1, (c >> 1) & 1, c >> 2)) > 0.0f;
        ASSERT_EQ(fine.occupied(cell), any) << i << " " << j << " " << k;
        fine_box += fine.occupied(cell);
        sheet_cells += fine.occupied(cell) && in_sheet(lo + Eigen::Vector3f::Constant(0.5f * h)) && !in_sheet(lo);
      }
  for (int i = 32; i < 96; ++i)
    for (int j = 32; j < 96; ++j)
      for (int k = 32; k < 96; ++k) coarse_box += coarse.occupied(Eigen::Vector3i(i, j, k));
  // The ball's surface cuts most cells at its rim: the refinement must drop a real share of
  // the 8 children of the coarse cells (a ball of 0.3 in cells of 1/32: ~30% fewer).
  EXPECT_LT(fine_box, 8 * coarse_box * 8 / 10);
  EXPECT_GT(fine_box, 0);
  // The sheet is kept although none of its cells' corners is in it: (0.4 / (1/64))^2 ~ 650 cells.
  EXPECT_GT(sheet_cells, 500);
}

TEST(RenderOccupancy, MarchingKeepsEverySampleInsideTheMatterAndDropsEmptyOnes) {
  const OccupancyGrid coarse = coarse_grid();
  const OccupancyGrid fine = refine_occupancy_grid(coarse, ball_density(), 2);
  const RayMarchOptions options;
  const float fine_diagonal = 1.7320508f * fine.cell_size_contracted();
  std::mt19937 rng(5);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::int64_t coarse_rim = 0, fine_rim = 0;  // samples in the box outside the ball
  const auto rim = [](const std::vector<float>& p, int n) {
    std::int64_t count = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3f x(p.data() + 3 * i);
      count += (x - kCentre).norm() >= kRadius && x.cwiseAbs().maxCoeff() < 1.0f;
    }
    return count;
  };
  for (int r = 0; r < 300; ++r) {
    const Eigen::Vector3f o = 0.95f * Eigen::Vector3f(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3f aim = kCentre + 0.25f * Eigen::Vector3f(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3f d = (aim - o).normalized();
    std::vector<float> t0(4096), t1(4096), pos(3 * 4096), f0(4096), f1(4096), fpos(3 * 4096);
    const int nc = march_ray(o, d, 0.0f, options.t_far, 0.37f, &coarse, options,
                             SampleSpan{t0.data(), t1.data(), pos.data(), 4096});
    const int nf = march_ray(o, d, 0.0f, options.t_far, 0.37f, &fine, options,
                             SampleSpan{f0.data(), f1.data(), fpos.data(), 4096});
    coarse_rim += rim(pos, nc), fine_rim += rim(fpos, nf);
    // Every coarse sample deeper than a fine cell's diagonal inside the ball is a fine sample,
    // at the same position (the refinement keeps the step lattice).
    int k = 0;
    for (int i = 0; i < nc; ++i) {
      const Eigen::Vector3f x(pos.data() + 3 * i);
      if ((x - kCentre).norm() > kRadius - fine_diagonal) continue;
      while (k < nf && f0[static_cast<std::size_t>(k)] < t0[static_cast<std::size_t>(i)]) ++k;
      ASSERT_LT(k, nf) << "ray " << r;
      EXPECT_EQ(f0[static_cast<std::size_t>(k)], t0[static_cast<std::size_t>(i)]) << "ray " << r;
    }
  }
  // Of the empty samples that the coarse cells at the rim let through in front of and behind
  // the ball, about half are gone (a coarse cell is ~9 steps across, a fine one ~4.6).
  EXPECT_GT(coarse_rim, 1000);
  EXPECT_LT(fine_rim, coarse_rim * 3 / 4);
}

TEST(RenderOccupancy, NeverUpdatedGridsStayAsTheyAreAndFactorsAreChecked) {
  const OccupancyGrid fresh;  // never updated: all occupied
  const OccupancyGrid same = refine_occupancy_grid(fresh, ball_density(), 2);
  EXPECT_EQ(same.resolution(), fresh.resolution());
  EXPECT_EQ(same.occupied_count(), fresh.n_cells());
  EXPECT_THROW(refine_occupancy_grid(coarse_grid(), ball_density(), 3), InputError);
  OccupancyGridOptions big;
  big.resolution = 258;  // 4 x 258 > 1024
  EXPECT_THROW(refine_occupancy_grid(OccupancyGrid(big), ball_density(), 4), InputError);
}

}  // namespace
}  // namespace adf::field
