#pragma once
// Sample generation along rays in the working frame (t_ray in working units, unit directions).
//
// Steps follow SampleSpacing (sample_spacing.h). A sample is the interval [t_start, t_end) with
// its position at the midpoint; it is kept when the occupancy cell of its midpoint is occupied
// (no grid: every sample is kept, so the samples tile [t_near, t_far] exactly).
// Empty space is skipped:
//  - inside the identity box [-1,1]^3 of the contraction, where cells are axis-aligned boxes of
//    the working frame, a run of empty cells is crossed in one jump (3D DDA to the first
//    occupied cell, crossing in one step the whole box of empty 4^3 blocks around the ray's block
//    (OccupancyGrid::empty_block_radius, from a Chebyshev distance per block), then whole lattice steps
//    to the last point before it, bit-identical to stepping: a ray crosses ~260 box steps of
//    which ~13 are occupied on the synth scene);
//  - beyond it a straight ray is a curve in the contracted cube, so the marcher steps and tests
//    (at most ~(1 / contracted_dt) ~ 300 cheap tests per ray with the default spacing).
// Early termination on transmittance happens in the compositor (volume_render.h), which needs
// densities; for rendering, march_ray_segment() resumes a ray so a renderer can stop marching
// once its transmittance is below 1e-4.
#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "adf/field/occupancy_grid.h"
#include "adf/field/sample_spacing.h"

namespace adf::field {

struct RayMarchOptions {
  SampleSpacing spacing;
  float t_near = 0.0f;             // used when RayBatch::t_near is null
  float t_far = 1e3f;              // used when RayBatch::t_far is null (contracted: |u| ~ 1.999)
  int max_samples_per_ray = 1024;  // samples beyond are dropped (the ray ends there)

  // Throws adf::InputError naming the field when a value is out of range.
  void check() const;
};

// Caller-owned output of one ray: arrays of `capacity` samples (position_work: 3 per sample).
// Null pointers: samples are only counted.
struct SampleSpan {
  float* t_start = nullptr;
  float* t_end = nullptr;
  float* position_work = nullptr;
  std::int64_t capacity = 0;
};

class BoxStepTable;

// Where a ray's march stands; start with {t_near}.
struct RayMarchCursor {
  float t = 0.0f;
  bool started = false;  // the first step (shortened by the jitter) has been taken
  bool done = false;     // t reached t_far
  // Optional table of the lattice the ray steps on (box_step_table.h): runs of empty cells are then
  // crossed by binary search instead of step by step, with the same samples. Used only where the
  // cursor's t is a point of it and the spacing is its own, so any table is safe to pass.
  const BoxStepTable* step_table = nullptr;
};

// Marches from cursor.t and writes up to min(max_new, out.capacity) samples (max_new only when
// counting). jitter in [0,1) shortens the first step to (1 - jitter) * dt (stratified training
// samples). Returns the number of samples written. The marcher stops after the max_new-th
// sample, so the next call resumes exactly there.
int march_ray_segment(const Eigen::Vector3f& origin_work, const Eigen::Vector3f& direction_work,
                      float t_far, float jitter, const OccupancyGrid* grid,
                      const SampleSpacing& spacing, int max_new, RayMarchCursor& cursor,
                      const SampleSpan& out);

// Whether march_ray_segment from t_begin (a fresh cursor, jitter 0) could write an occupied
// sample before t_end, answered without walking the step lattice where that is cheap. When the
// segment ends inside the identity box [-1,1]^3: the part before the box is marched as
// march_ray_segment does, the part inside by a DDA over the cells the ray crosses (a sample
// whose midpoint is in an occupied cell makes the ray cross that cell), so false means no such
// sample up to float rounding at cell faces, and true may also mean the ray only clips an
// occupied cell between two midpoints. Otherwise (the segment leaves the box) it marches the
// whole segment: exact.
bool may_have_occupied_sample(const Eigen::Vector3f& origin_work, const Eigen::Vector3f& direction_work,
                              float t_begin, float t_end, const OccupancyGrid& grid, const SampleSpacing& spacing);

// A whole ray from t_near, at most options.max_samples_per_ray samples.
int march_ray(const Eigen::Vector3f& origin_work, const Eigen::Vector3f& direction_work,
              float t_near, float t_far, float jitter, const OccupancyGrid* grid,
              const RayMarchOptions& options, const SampleSpan& out);

// A batch of rays, arrays of n_rays (origins/directions: 3 floats each). Null t_near/t_far take
// the options' values; null jitter means 0.
struct RayBatch {
  const float* origins_work = nullptr;
  const float* directions_work = nullptr;
  const float* t_near = nullptr;
  const float* t_far = nullptr;
  const float* jitter = nullptr;
  std::int64_t n_rays = 0;
};

// Flat SoA samples of a batch: ray r owns samples [ray_offset[r], ray_offset[r+1]).
// Reused across batches: the vectors only grow, so steady-state batches do not allocate.
struct RaySamples {
  std::vector<float> t_start, t_end;
  std::vector<float> position_work;    // 3 per sample, xyz
  std::vector<std::int32_t> ray_index; // owning ray of each sample
  std::vector<std::int64_t> ray_offset;  // n_rays + 1
  std::int64_t n_samples = 0;            // valid prefix of the sample arrays
};

// Two parallel passes (count, prefix sum, fill): deterministic, exact compaction.
void generate_samples(const RayBatch& rays, const OccupancyGrid* grid,
                      const RayMarchOptions& options, RaySamples& out);

}  // namespace adf::field
