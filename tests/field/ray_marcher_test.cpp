#include "adf/field/ray_marcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "adf/core/error.h"
#include "adf/field/box_step_table.h"
#include "adf/field/contraction.h"

namespace adf::field {
namespace {

struct Samples {
  std::vector<float> t_start, t_end, position;
  int n = 0;
};

Samples march(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_near, float t_far,
              float jitter, const OccupancyGrid* grid, const RayMarchOptions& options) {
  Samples s;
  const auto cap = static_cast<std::size_t>(options.max_samples_per_ray);
  s.t_start.resize(cap);
  s.t_end.resize(cap);
  s.position.resize(3 * cap);
  s.n = march_ray(o, d, t_near, t_far, jitter, grid, options,
                  SampleSpan{s.t_start.data(), s.t_end.data(), s.position.data(), options.max_samples_per_ray});
  return s;
}

// Plain step-and-test reference (no empty-cell jumps).
Samples march_reference(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_near, float t_far,
                        float jitter, const OccupancyGrid& grid, const RayMarchOptions& options) {
  Samples s;
  float t = t_near;
  bool first = true;
  while (t < t_far && s.n < options.max_samples_per_ray) {
    float dt = options.spacing.step(t, inf_norm(o + t * d));
    if (first) dt *= 1.0f - jitter;
    first = false;
    const float t_next = std::min(t + dt, t_far);
    const Eigen::Vector3f mid = o + (0.5f * (t + t_next)) * d;
    if (grid.occupied_work(mid)) {
      s.t_start.push_back(t);
      s.t_end.push_back(t_next);
      s.position.insert(s.position.end(), {mid.x(), mid.y(), mid.z()});
      ++s.n;
    }
    t = t_next;
  }
  return s;
}

Eigen::Vector3f random_unit(std::mt19937& rng) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  return Eigen::Vector3f(normal(rng), normal(rng), normal(rng)).normalized();
}

// Grid whose occupied cells are exactly those intersecting a ball given in contracted space.
OccupancyGrid ball_grid(const Eigen::Vector3f& center_u, float radius_u) {
  OccupancyGrid grid;  // 128^3
  const int res = grid.resolution();
  const float h = grid.cell_size_contracted();
  std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
  for (int ix = 0; ix < res; ++ix)
    for (int iy = 0; iy < res; ++iy)
      for (int iz = 0; iz < res; ++iz) {
        const Eigen::Vector3f lo = grid.cell_min_contracted(Eigen::Vector3i(ix, iy, iz));
        const Eigen::Vector3f nearest = center_u.cwiseMax(lo).cwiseMin((lo.array() + h).matrix());
        if ((nearest - center_u).norm() < radius_u) values[static_cast<std::size_t>(grid.cell_index(ix, iy, iz))] = 1.0f;
      }
  grid.load(values, 1, "test grid");
  return grid;
}

TEST(RayMarcher, SamplesTileTheRayWithoutAGrid) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> uj(0.0f, 0.999f);
  const RayMarchOptions options;
  for (int r = 0; r < 50; ++r) {
    const Eigen::Vector3f o = 0.9f * random_unit(rng), d = random_unit(rng);
    const float t_near = 0.05f, jitter = r == 0 ? 0.0f : uj(rng);
    const Samples s = march(o, d, t_near, options.t_far, jitter, nullptr, options);
    ASSERT_GT(s.n, 0);
    // The defaults reach t_far = 1e3 well within the per-ray budget.
    ASSERT_LT(s.n, options.max_samples_per_ray);
    EXPECT_EQ(s.t_start[0], t_near);
    EXPECT_EQ(s.t_end[static_cast<std::size_t>(s.n - 1)], options.t_far);
    for (int i = 0; i < s.n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      EXPECT_GT(s.t_end[k], s.t_start[k]);
      if (i > 0) {
        EXPECT_EQ(s.t_start[k], s.t_end[k - 1]);  // no gap, no overlap
      }
      const Eigen::Vector3f mid = o + (0.5f * (s.t_start[k] + s.t_end[k])) * d;
      EXPECT_EQ(Eigen::Vector3f(s.position.data() + 3 * i), mid);
    }
  }
}

TEST(RayMarcher, SphereGridSamplesOnlyTheSphereAndNeverMissesIt) {
  const Eigen::Vector3f center(0.2f, -0.1f, 0.3f);
  const float radius = 0.35f;
  const OccupancyGrid grid = ball_grid(center, radius);  // inside the identity box: u = x
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> uj(0.0f, 0.999f);
  const RayMarchOptions options;
  int hits = 0;
  for (int r = 0; r < 400; ++r) {
    // Cameras inside the unit ball and outside the unit box, aimed near the sphere.
    const Eigen::Vector3f o = (r % 2 ? 0.95f : 3.0f) * random_unit(rng);
    const Eigen::Vector3f d = (center + 0.5f * random_unit(rng) - o).normalized();
    const float jitter = uj(rng);
    const Samples s = march(o, d, 0.0f, options.t_far, jitter, &grid, options);
    bool inside = false;
    for (int i = 0; i < s.n; ++i) {
      const Eigen::Vector3f x(s.position.data() + 3 * i);
      EXPECT_TRUE(grid.occupied_work(x));
      // Occupied cells intersect the ball: a sample is within a cell diagonal of it.
      EXPECT_LT((x - center).norm(), radius + 1.7320508f * grid.cell_size_contracted());
      inside = inside || (x - center).norm() < radius;
    }
    // Ray/sphere chord: rays with a chord longer than two steps must get a sample inside.
    const float b = d.dot(o - center);
    const float disc = b * b - ((o - center).squaredNorm() - radius * radius);
    const float chord = disc > 0.0f ? 2.0f * std::sqrt(disc) : 0.0f;
    if (chord > 2.0f * options.spacing.step(4.0f, 1.0f)) {
      EXPECT_TRUE(inside) << "ray " << r;
      ++hits;
    }
    // The empty-cell jumps keep the step lattice: same samples as plain step-and-test.
    const Samples ref = march_reference(o, d, 0.0f, options.t_far, jitter, grid, options);
    ASSERT_EQ(s.n, ref.n) << "ray " << r;
    for (int i = 0; i < s.n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      EXPECT_EQ(s.t_start[k], ref.t_start[k]);
      EXPECT_EQ(s.t_end[k], ref.t_end[k]);
    }
  }
  EXPECT_GT(hits, 100);  // the test exercised many hitting rays
}

// Same samples, bit for bit, as the step-and-test reference.
void expect_same_samples(const Samples& s, const Samples& ref, int ray) {
  ASSERT_EQ(s.n, ref.n) << "ray " << ray;
  for (int i = 0; i < s.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    ASSERT_EQ(s.t_start[k], ref.t_start[k]) << "ray " << ray << " sample " << i;
    ASSERT_EQ(s.t_end[k], ref.t_end[k]) << "ray " << ray << " sample " << i;
  }
}

TEST(RayMarcher, SparseIsolatedCellsMatchStepAndTest) {
  // A few isolated occupied cells far apart: most of the identity box is empty space that the
  // marcher crosses in boxes of many blocks (OccupancyGrid::empty_block_radius). 128 cells (the
  // identity box is cells [32, 96), block-aligned) and 90 cells (22.5 blocks: neither the box
  // faces nor the grid's edge fall on block faces).
  for (const int res : {128, 90}) {
    OccupancyGridOptions grid_options;
    grid_options.resolution = res;
    OccupancyGrid grid(grid_options);
    const float h = grid.cell_size_contracted();
    std::vector<Eigen::Vector3i> cells;
    for (const Eigen::Vector3f& u : {Eigen::Vector3f(-0.7f, -0.6f, -0.8f), Eigen::Vector3f(0.65f, 0.7f, -0.55f),
                                     Eigen::Vector3f(0.02f, -0.03f, 0.01f), Eigen::Vector3f(-0.6f, 0.75f, 0.7f),
                                     Eigen::Vector3f(0.8f, -0.7f, 0.6f), Eigen::Vector3f(1.5f, 0.2f, -0.3f)})
      cells.push_back(grid.cell_of_contracted(u));
    std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
    for (const Eigen::Vector3i& c : cells)
      values[static_cast<std::size_t>(grid.cell_index(c.x(), c.y(), c.z()))] = 1.0f;
    grid.load_with_threshold(values, 1, 0.5f, "test grid");
    int max_radius = -1;  // over the identity box's cells
    const int first = grid.cell_of_contracted(Eigen::Vector3f::Constant(-1.0f)).x();
    for (int i = first; i < res - first; ++i)
      for (int j = first; j < res - first; ++j)
        for (int k = first; k < res - first; ++k)
          max_radius = std::max(max_radius, grid.empty_block_radius(Eigen::Vector3i(i, j, k)));
    ASSERT_GE(max_radius, 4);  // some crossings are boxes of 9^3 blocks or more

    std::mt19937 rng(static_cast<std::uint32_t>(20 + res));
    std::uniform_real_distribution<float> uj(0.0f, 0.999f), u_cell(-0.7f, 0.7f);
    const RayMarchOptions options;
    int rays_with_samples = 0, r = 0;
    const auto check = [&](const Eigen::Vector3f& o, const Eigen::Vector3f& d) {
      const float jitter = uj(rng);
      const Samples s = march(o, d, 0.0f, options.t_far, jitter, &grid, options);
      const Samples ref = march_reference(o, d, 0.0f, options.t_far, jitter, grid, options);
      expect_same_samples(s, ref, r++);
      rays_with_samples += s.n > 0;
    };
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const Eigen::Vector3f center = grid.cell_min_contracted(cells[c]) + Eigen::Vector3f::Constant(0.5f * h);
      // Background cell: its contracted centre, uncontracted (rays only from inside the box).
      const bool background = inf_norm(center) >= 1.0f;
      const Eigen::Vector3f target_work = background ? uncontract(center) : center;
      for (int n = 0; n < 60; ++n) {
        // Aimed within +-0.7 cell of the centre: hits, grazes and near misses.
        const Eigen::Vector3f offset = h * Eigen::Vector3f(u_cell(rng), u_cell(rng), u_cell(rng));
        const Eigen::Vector3f aim = background ? target_work : Eigen::Vector3f(center + offset);
        const Eigen::Vector3f o = (background || n % 2 ? 0.9f : 3.0f) * random_unit(rng);
        check(o, (aim - o).normalized());
      }
      if (background) continue;
      // Axis-parallel rays (two zero components) through the cell, from both sides, from inside
      // and from outside the box; and rays in an axis plane (one zero component).
      for (int a = 0; a < 3; ++a)
        for (const float side : {-1.0f, 1.0f})
          for (const float dist : {0.5f, 3.0f}) {
            Eigen::Vector3f o = center + h * Eigen::Vector3f(u_cell(rng), u_cell(rng), u_cell(rng));
            o[a] = side * dist;
            Eigen::Vector3f d = Eigen::Vector3f::Zero();
            d[a] = -side;
            check(o, d);
            Eigen::Vector3f o_plane = 0.9f * random_unit(rng);
            o_plane[(a + 1) % 3] = center[(a + 1) % 3];
            Eigen::Vector3f d_plane = center - o_plane;
            d_plane[(a + 1) % 3] = 0.0f;
            check(o_plane, d_plane.normalized());
          }
    }
    // Rays in random directions, mostly through empty space.
    for (int n = 0; n < 200; ++n) {
      const Eigen::Vector3f o = (n % 2 ? 0.95f : 3.0f) * random_unit(rng);
      check(o, n % 2 ? random_unit(rng) : Eigen::Vector3f((0.5f * random_unit(rng) - o).normalized()));
    }
    EXPECT_GT(rays_with_samples, 150) << "resolution " << res;  // many rays met an isolated cell
  }
}

// Rays that carry the step table of their lattice (box_step_table.h: inference rays from t_near,
// jitter 0) give the step-and-test reference's samples bit for bit; so do resumed segments.
TEST(RayMarcher, StepTableGivesTheSameSamples) {
  OccupancyGridOptions grid_options;
  grid_options.resolution = 128;
  OccupancyGrid grid(grid_options);
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> u(-0.9f, 0.9f);
  std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
  for (int c = 0; c < 300; ++c) {  // clusters of 2^3 cells, mostly far apart
    const Eigen::Vector3i cell = grid.cell_of_contracted(Eigen::Vector3f(u(rng), u(rng), u(rng)));
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3i n = cell + Eigen::Vector3i(k & 1, (k >> 1) & 1, k >> 2);
      values[static_cast<std::size_t>(grid.cell_index(n.x(), n.y(), n.z()))] = 1.0f;
    }
  }
  grid.load_with_threshold(values, 1, 0.5f, "test grid");
  const RayMarchOptions options;
  const BoxStepTable table(options.t_near, options.spacing);
  int with_samples = 0;
  for (int r = 0; r < 400; ++r) {
    const Eigen::Vector3f o = 0.9f * u(rng) * random_unit(rng), d = random_unit(rng);
    const Samples ref = march_reference(o, d, options.t_near, options.t_far, 0.0f, grid, options);
    Samples s;
    const auto cap = static_cast<std::size_t>(options.max_samples_per_ray);
    s.t_start.resize(cap), s.t_end.resize(cap), s.position.resize(3 * cap);
    RayMarchCursor cursor{options.t_near, false, false, &table};
    while (!cursor.done && s.n < options.max_samples_per_ray) {  // segments of 3 samples
      const int k = march_ray_segment(o, d, options.t_far, 0.0f, &grid, options.spacing, 3, cursor,
                                      SampleSpan{s.t_start.data() + s.n, s.t_end.data() + s.n,
                                                 s.position.data() + 3 * s.n, options.max_samples_per_ray - s.n});
      if (k == 0) break;
      s.n += k;
    }
    expect_same_samples(s, ref, r);
    with_samples += s.n > 0;
  }
  EXPECT_GT(with_samples, 100);
}

// may_have_occupied_sample against the exact answer (a march that stops at the first occupied
// sample): never false where a sample is occupied (the hybrid renderer skips that space), and
// true without one only for rays that clip an occupied cell between two midpoints.
TEST(RayMarcher, OccupiedSampleFilterNeverMissesAnOccupiedSample) {
  for (const int res : {128, 90}) {  // 90: the box faces are not cell faces
    OccupancyGridOptions grid_options;
    grid_options.resolution = res;
    OccupancyGrid grid(grid_options);
    std::mt19937 rng(static_cast<std::uint32_t>(40 + res));
    std::uniform_real_distribution<float> u(-1.9f, 1.9f), unit(0.0f, 1.0f);
    // 400 clusters of 2^3 occupied cells, in the box and in the shell.
    std::vector<float> values(static_cast<std::size_t>(grid.n_cells()), 0.0f);
    for (int c = 0; c < 400; ++c) {
      const Eigen::Vector3i cell = grid.cell_of_contracted(Eigen::Vector3f(u(rng), u(rng), u(rng)));
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3i n = (cell + Eigen::Vector3i(k & 1, (k >> 1) & 1, k >> 2)).cwiseMin(res - 1);
        values[static_cast<std::size_t>(grid.cell_index(n.x(), n.y(), n.z()))] = 1.0f;
      }
    }
    grid.load_with_threshold(values, 1, 0.5f, "test grid");
    const SampleSpacing spacing;
    int exact_true = 0, filter_true = 0, checked = 0;
    for (int r = 0; r < 4000; ++r) {
      // Origins inside the box and outside it; segments that end inside the box or beyond it.
      const Eigen::Vector3f o = (r % 2 ? 0.95f * unit(rng) : 1.5f + 2.0f * unit(rng)) * random_unit(rng);
      const Eigen::Vector3f d = random_unit(rng);
      const float t_end = 0.05f + 4.0f * unit(rng);
      RayMarchCursor cursor{0.0f, false, false};
      const bool exact = march_ray_segment(o, d, t_end, 0.0f, &grid, spacing, 1, cursor, SampleSpan{}) > 0;
      const bool filter = may_have_occupied_sample(o, d, 0.0f, t_end, grid, spacing);
      ++checked;
      exact_true += exact, filter_true += filter;
      if (exact) {
        EXPECT_TRUE(filter) << "ray " << r << " res " << res;
      }
    }
    ASSERT_GT(exact_true, checked / 40);  // the clusters are met often enough to matter (220, 408)
    // Clipping a cell between two midpoints (steps ~1/9 of a 128^3 cell) is rare: measured 0
    // such rays at either resolution; a filter that ignored the shell or the box would be far off.
    EXPECT_LE(filter_true - exact_true, exact_true / 10) << "res " << res;
  }
}

TEST(RayMarcher, BackgroundBallInContractedSpace) {
  const Eigen::Vector3f center_u(1.6f, 0.3f, -0.2f);
  const float radius_u = 0.15f;
  const OccupancyGrid grid = ball_grid(center_u, radius_u);
  const Eigen::Vector3f target = uncontract(center_u);
  std::mt19937 rng(3);
  const RayMarchOptions options;
  for (int r = 0; r < 100; ++r) {
    const Eigen::Vector3f o = 0.9f * random_unit(rng);
    const Eigen::Vector3f d = (target - o).normalized();
    const Samples s = march(o, d, 0.0f, options.t_far, 0.0f, &grid, options);
    bool inside = false;
    for (int i = 0; i < s.n; ++i) {
      const Eigen::Vector3f u = contract(Eigen::Vector3f(s.position.data() + 3 * i));
      EXPECT_LT((u - center_u).norm(), radius_u + 1.7320508f * grid.cell_size_contracted());
      inside = inside || (u - center_u).norm() < radius_u;
    }
    EXPECT_TRUE(inside) << "ray " << r;
  }
}

TEST(RayMarcher, SegmentsResumeExactly) {
  const OccupancyGrid grid = ball_grid(Eigen::Vector3f(0.0f, 0.0f, 0.0f), 0.5f);
  const RayMarchOptions options;
  const Eigen::Vector3f o(0.9f, 0.1f, 0.0f), d = Eigen::Vector3f(-1.0f, 0.05f, 0.02f).normalized();
  const Samples whole = march(o, d, 0.0f, options.t_far, 0.3f, &grid, options);
  std::vector<float> t0(7), t1(7), pos(21);
  RayMarchCursor cursor{0.0f};
  std::vector<float> all_t0;
  while (!cursor.done) {
    const int n = march_ray_segment(o, d, options.t_far, 0.3f, &grid, options.spacing, 7, cursor,
                                    SampleSpan{t0.data(), t1.data(), pos.data(), 7});
    all_t0.insert(all_t0.end(), t0.begin(), t0.begin() + n);
    if (n == 0) break;
  }
  EXPECT_TRUE(cursor.done);
  ASSERT_EQ(static_cast<int>(all_t0.size()), whole.n);
  for (int i = 0; i < whole.n; ++i) EXPECT_EQ(all_t0[static_cast<std::size_t>(i)], whole.t_start[static_cast<std::size_t>(i)]);
}

TEST(RayMarcher, BatchIsTheConcatenationOfRays) {
  const OccupancyGrid grid = ball_grid(Eigen::Vector3f(0.1f, 0.0f, 0.0f), 0.4f);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> uj(0.0f, 0.999f);
  const int n_rays = 300;
  std::vector<float> origins, directions, jitter;
  for (int r = 0; r < n_rays; ++r) {
    const Eigen::Vector3f o = 0.9f * random_unit(rng);
    const Eigen::Vector3f d = (0.3f * random_unit(rng) - o).normalized();
    origins.insert(origins.end(), {o.x(), o.y(), o.z()});
    directions.insert(directions.end(), {d.x(), d.y(), d.z()});
    jitter.push_back(uj(rng));
  }
  RayMarchOptions options;
  options.max_samples_per_ray = 64;  // some rays are truncated
  RayBatch batch;
  batch.origins_work = origins.data();
  batch.directions_work = directions.data();
  batch.jitter = jitter.data();
  batch.n_rays = n_rays;
  RaySamples out;
  generate_samples(batch, &grid, options, out);
  ASSERT_EQ(out.ray_offset.size(), static_cast<std::size_t>(n_rays + 1));
  EXPECT_EQ(out.ray_offset.back(), out.n_samples);
  for (int r = 0; r < n_rays; ++r) {
    const Samples s = march(Eigen::Vector3f(origins.data() + 3 * r), Eigen::Vector3f(directions.data() + 3 * r),
                            options.t_near, options.t_far, jitter[static_cast<std::size_t>(r)], &grid, options);
    const std::int64_t begin = out.ray_offset[static_cast<std::size_t>(r)];
    ASSERT_EQ(out.ray_offset[static_cast<std::size_t>(r + 1)] - begin, s.n);
    for (int i = 0; i < s.n; ++i) {
      const auto k = static_cast<std::size_t>(begin + i);
      EXPECT_EQ(out.t_start[k], s.t_start[static_cast<std::size_t>(i)]);
      EXPECT_EQ(out.position_work[3 * k + 2], s.position[static_cast<std::size_t>(3 * i + 2)]);
      EXPECT_EQ(out.ray_index[k], r);
    }
  }
  // A second, smaller batch reuses the buffers without shrinking them.
  const std::size_t capacity = out.t_start.size();
  batch.n_rays = 10;
  generate_samples(batch, &grid, options, out);
  EXPECT_EQ(out.t_start.size(), capacity);
  EXPECT_EQ(out.ray_offset.back(), out.n_samples);
}

TEST(RayMarcher, OptionsAreChecked) {
  RayMarchOptions options;
  options.t_far = -1.0f;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.spacing.dt_min = 0.0f;
  EXPECT_THROW(options.check(), InputError);
}

}  // namespace
}  // namespace adf::field
