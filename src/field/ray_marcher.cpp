#include "adf/field/ray_marcher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/field/box_step_table.h"
#include "adf/field/contraction.h"

namespace adf::field {

void RayMarchOptions::check() const {
  spacing.check();
  const std::string what = "ray march options";
  if (!(t_near >= 0.0f && std::isfinite(t_near)))
    throw_input_error(what, "t_near", "expected a finite value >= 0, got " + std::to_string(t_near));
  if (!(t_far > t_near && std::isfinite(t_far)))
    throw_input_error(what, "t_far", "expected a finite value > t_near, got " + std::to_string(t_far));
  if (max_samples_per_ray < 1)
    throw_input_error(what, "max_samples_per_ray",
                      "expected >= 1, got " + std::to_string(max_samples_per_ray));
}

namespace {

// Ray distance where the ray leaves the axis-aligned working-frame box [lo, lo + h]^3.
float exit_distance(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                    const Eigen::Vector3f& lo, float h) {
  float t_exit = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (direction[a] > 0.0f) t_exit = std::min(t_exit, (lo[a] + h - origin[a]) / direction[a]);
    else if (direction[a] < 0.0f) t_exit = std::min(t_exit, (lo[a] - origin[a]) / direction[a]);
  }
  return t_exit;
}

// What the identity-box DDA needs of a ray, computed once per call.
struct BoxWalk {
  Eigen::Vector3f inv_dir;  // 1 / direction (inf where a component is 0)
  float t_box_exit;         // where the ray leaves [-1, 1]^3
};

BoxWalk box_walk(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction) {
  BoxWalk w;
  for (int a = 0; a < 3; ++a)
    w.inv_dir[a] = direction[a] != 0.0f ? 1.0f / direction[a] : std::numeric_limits<float>::infinity();
  w.t_box_exit = exit_distance(origin, direction, Eigen::Vector3f::Constant(-1.0f), 2.0f);
  return w;
}

// Ray distance where the run of empty cells that begins with `cell` (empty, inside the identity
// box, where contracted = working coordinates) ends: where the ray enters the first occupied
// cell, leaves the box, or reaches t_limit. A 3D DDA (Amanatides-Woo: each crossing computed
// from the cell index, not accumulated) that crosses, in one step, the whole box of blocks
// around an empty block that holds no occupied cell (OccupancyGrid::empty_block_radius: the
// blocks within Chebyshev distance r, cut at the grid's edges; r = 0 is the block itself). On
// leaving the box, the cell across the exit face is the neighbour along the exit axis and, along
// the other two, the one holding the exit point, kept inside the box: the box is convex and holds
// the ray's current point, and the exit face is the first one the ray reaches, so the exact exit
// point lies in the box along those axes. The result does not depend on how the empty run is cut
// into boxes: the run ends on the face of the first occupied cell (or where the ray leaves the
// grid or reaches t_limit), and each crossing is computed from that face's index alone.
float empty_run_end(const OccupancyGrid& grid, Eigen::Vector3i cell, const Eigen::Vector3f& origin,
                    const Eigen::Vector3f& direction, const BoxWalk& w, float t_limit) {
  constexpr int kBlock = OccupancyGrid::kBlock;
  const float h = grid.cell_size_contracted();
  const float inv_h = 1.0f / h;
  const int res = grid.resolution();
  t_limit = std::min(t_limit, w.t_box_exit);
  Eigen::Vector3i step;
  for (int a = 0; a < 3; ++a) step[a] = direction[a] > 0.0f ? 1 : (direction[a] < 0.0f ? -1 : 0);
  for (;;) {
    const int radius = grid.empty_block_radius(cell);  // -1: the block holds an occupied cell
    const bool whole_box = radius >= 0;
    Eigen::Vector3i lo = cell, hi = cell;  // the cells of the box being crossed
    if (whole_box)
      for (int a = 0; a < 3; ++a) {
        const int block = cell[a] / kBlock;
        lo[a] = std::max(block - radius, 0) * kBlock;
        hi[a] = std::min((block + radius + 1) * kBlock, res) - 1;
      }
    float t_exit = std::numeric_limits<float>::infinity();
    int axis = 0;
    for (int a = 0; a < 3; ++a) {
      if (step[a] == 0) continue;
      const int face = step[a] > 0 ? hi[a] + 1 : lo[a];
      const float t = (static_cast<float>(face) * h - kContractedHalfExtent - origin[a]) * w.inv_dir[a];
      if (t < t_exit) t_exit = t, axis = a;
    }
    if (!(t_exit < t_limit)) return t_limit;
    const int across = step[axis] > 0 ? hi[axis] + 1 : lo[axis] - 1;
    if (across < 0 || across >= res) return t_exit;
    if (whole_box)
      for (int a = 0; a < 3; ++a) {
        if (a == axis) continue;
        const float u = origin[a] + t_exit * direction[a];
        cell[a] = std::clamp(static_cast<int>(std::floor((u + kContractedHalfExtent) * inv_h)), lo[a], hi[a]);
      }
    cell[axis] = across;
    if (grid.occupied(cell)) return t_exit;
  }
}

}  // namespace

int march_ray_segment(const Eigen::Vector3f& origin_work, const Eigen::Vector3f& direction_work,
                      float t_far, float jitter, const OccupancyGrid* grid,
                      const SampleSpacing& spacing, int max_new, RayMarchCursor& cursor,
                      const SampleSpan& out) {
  ADF_CHECK(jitter >= 0.0f && jitter < 1.0f, "jitter must lie in [0, 1)");
  const bool write = out.t_start != nullptr;
  const std::int64_t limit = write ? std::min<std::int64_t>(max_new, out.capacity) : max_new;
  const BoxWalk walk = grid != nullptr ? box_walk(origin_work, direction_work) : BoxWalk{};
  float t = cursor.t;
  int n = 0;
  while (n < limit) {
    if (t >= t_far) break;
    const Eigen::Vector3f x = origin_work + t * direction_work;
    const float m = inf_norm(x);
    if (grid != nullptr && m < 1.0f) {
      const Eigen::Vector3i cell = grid->cell_of_contracted(x);  // identity region: u = x
      if (!grid->occupied(cell)) {
        // Jump by whole steps (keeping the jittered step lattice) over the run of empty cells
        // to the last step point before it ends; the step that crosses its end is then tested
        // normally.
        const float t_run_end = empty_run_end(*grid, cell, origin_work, direction_work, walk, t_far);
        float dt = spacing.step(t, 1.0f);
        if (!cursor.started) dt *= 1.0f - jitter;
        if (t + dt < t_run_end) {
          cursor.started = true;
          if (cursor.step_table == nullptr || !cursor.step_table->advance(t + dt, t_run_end, spacing, t))
            t = advance_box_lattice(t + dt, t_run_end, spacing);
          continue;
        }
      }
    }
    float dt = spacing.step(t, m);
    if (!cursor.started) {
      dt *= 1.0f - jitter;
      cursor.started = true;
    }
    const float t_next = std::min(t + dt, t_far);
    const float t_mid = 0.5f * (t + t_next);
    const Eigen::Vector3f x_mid = origin_work + t_mid * direction_work;
    if (grid == nullptr || grid->occupied_work(x_mid)) {
      if (write) {
        out.t_start[n] = t;
        out.t_end[n] = t_next;
        out.position_work[3 * n + 0] = x_mid.x();
        out.position_work[3 * n + 1] = x_mid.y();
        out.position_work[3 * n + 2] = x_mid.z();
      }
      ++n;
    }
    t = t_next;
  }
  cursor.t = t;
  cursor.done = t >= t_far;
  return n;
}

bool may_have_occupied_sample(const Eigen::Vector3f& origin_work, const Eigen::Vector3f& direction_work,
                              float t_begin, float t_end, const OccupancyGrid& grid, const SampleSpacing& spacing) {
  if (!(t_end > t_begin)) return false;
  const auto marched_any = [&](float t0, float t1) {
    RayMarchCursor cursor{t0, false, false};
    return march_ray_segment(origin_work, direction_work, t1, 0.0f, &grid, spacing, 1, cursor, SampleSpan{}) > 0;
  };
  const BoxWalk walk = box_walk(origin_work, direction_work);
  float t_in = -std::numeric_limits<float>::infinity();  // where the ray enters [-1, 1]^3
  for (int a = 0; a < 3; ++a) {
    if (direction_work[a] != 0.0f) {
      const float t_lo = (-1.0f - origin_work[a]) * walk.inv_dir[a], t_hi = (1.0f - origin_work[a]) * walk.inv_dir[a];
      t_in = std::max(t_in, std::min(t_lo, t_hi));
    } else if (std::abs(origin_work[a]) > 1.0f) {
      t_in = std::numeric_limits<float>::infinity();  // parallel to the slab, outside it
    }
  }
  if (!(t_in < walk.t_box_exit) || t_end > walk.t_box_exit) return marched_any(t_begin, t_end);
  if (t_begin < t_in && marched_any(t_begin, std::min(t_in, t_end))) return true;
  const float t = std::max(t_begin, t_in);
  if (!(t < t_end)) return false;
  // The cell at t, kept among the box's cells (the point may sit on the box's face).
  Eigen::Vector3i cell = grid.cell_of_contracted(origin_work + t * direction_work);
  const int box_lo = grid.cell_of_contracted(Eigen::Vector3f::Constant(-1.0f))[0];
  const int box_hi = grid.cell_of_contracted(Eigen::Vector3f::Constant(std::nextafter(1.0f, 0.0f)))[0];
  for (int a = 0; a < 3; ++a) cell[a] = std::clamp(cell[a], box_lo, box_hi);
  if (grid.occupied(cell)) return true;
  return empty_run_end(grid, cell, origin_work, direction_work, walk, t_end) < t_end;
}

int march_ray(const Eigen::Vector3f& origin_work, const Eigen::Vector3f& direction_work,
              float t_near, float t_far, float jitter, const OccupancyGrid* grid,
              const RayMarchOptions& options, const SampleSpan& out) {
  RayMarchCursor cursor{t_near};
  return march_ray_segment(origin_work, direction_work, t_far, jitter, grid, options.spacing,
                           options.max_samples_per_ray, cursor, out);
}

void generate_samples(const RayBatch& rays, const OccupancyGrid* grid,
                      const RayMarchOptions& options, RaySamples& out) {
  options.check();
  const std::int64_t n_rays = rays.n_rays;
  out.ray_offset.resize(static_cast<std::size_t>(n_rays + 1));
  out.ray_offset[0] = 0;

  auto ray_args = [&](std::int64_t r, Eigen::Vector3f& o, Eigen::Vector3f& d, float& t_near,
                      float& t_far, float& jitter) {
    o = Eigen::Vector3f(rays.origins_work + 3 * r);
    d = Eigen::Vector3f(rays.directions_work + 3 * r);
    t_near = rays.t_near != nullptr ? rays.t_near[r] : options.t_near;
    t_far = rays.t_far != nullptr ? rays.t_far[r] : options.t_far;
    jitter = rays.jitter != nullptr ? rays.jitter[r] : 0.0f;
  };

  parallel_for(0, n_rays, 64, [&](std::int64_t r) {
    Eigen::Vector3f o, d;
    float t_near, t_far, jitter;
    ray_args(r, o, d, t_near, t_far, jitter);
    out.ray_offset[static_cast<std::size_t>(r + 1)] =
        march_ray(o, d, t_near, t_far, jitter, grid, options, SampleSpan{});
  });
  for (std::int64_t r = 0; r < n_rays; ++r)
    out.ray_offset[static_cast<std::size_t>(r + 1)] += out.ray_offset[static_cast<std::size_t>(r)];
  const std::int64_t total = out.ray_offset[static_cast<std::size_t>(n_rays)];
  out.n_samples = total;
  if (static_cast<std::int64_t>(out.t_start.size()) < total) {
    out.t_start.resize(static_cast<std::size_t>(total));
    out.t_end.resize(static_cast<std::size_t>(total));
    out.position_work.resize(static_cast<std::size_t>(3 * total));
    out.ray_index.resize(static_cast<std::size_t>(total));
  }

  parallel_for(0, n_rays, 64, [&](std::int64_t r) {
    Eigen::Vector3f o, d;
    float t_near, t_far, jitter;
    ray_args(r, o, d, t_near, t_far, jitter);
    const std::int64_t begin = out.ray_offset[static_cast<std::size_t>(r)];
    const std::int64_t count = out.ray_offset[static_cast<std::size_t>(r + 1)] - begin;
    const SampleSpan span{out.t_start.data() + begin, out.t_end.data() + begin,
                          out.position_work.data() + 3 * begin, count};
    const int written = march_ray(o, d, t_near, t_far, jitter, grid, options, span);
    ADF_CHECK(written == count, "the fill pass must reproduce the count pass");
    std::fill_n(out.ray_index.data() + begin, count, static_cast<std::int32_t>(r));
  });
}

}  // namespace adf::field
