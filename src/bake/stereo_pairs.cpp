#include "adf/bake/stereo_pairs.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "adf/core/error.h"
#include "adf/core/random.h"

namespace adf::bake {
namespace {

// One end of a range: a positive finite number, with an "r" suffix for camera radii.
double parse_end(std::string text, bool& radius_fraction, const std::string& where, const std::string& whole) {
  radius_fraction = !text.empty() && text.back() == 'r';
  if (radius_fraction) text.pop_back();
  char* end = nullptr;
  const double value = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value) || value <= 0.0)
    throw_input_error(where, "'" + whole + "'",
                      "expected MIN:MAX, two positive numbers in input units, or MINr:MAXr in camera radii");
  return value;
}

}  // namespace

BaselineRange parse_baseline_range(const std::string& text, const std::string& where) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos)
    throw_input_error(where, "'" + text + "'", "expected MIN:MAX (input units) or MINr:MAXr (camera radii)");
  BaselineRange range;
  bool max_in_radii = false;
  range.min = parse_end(text.substr(0, colon), range.radius_fraction, where, text);
  range.max = parse_end(text.substr(colon + 1), max_in_radii, where, text);
  if (max_in_radii != range.radius_fraction)
    throw_input_error(where, "'" + text + "'", "expected both ends in one unit (both with 'r' or neither)");
  if (range.max < range.min) throw_input_error(where, "'" + text + "'", "expected MIN <= MAX");
  return range;
}

void StereoOptions::check() const { parse_baseline_range(baseline, "--baseline"); }

Rigid3d right_cam_from_world(const Rigid3d& left_cam_from_world, double baseline) {
  Rigid3d right = left_cam_from_world;
  right.translation.x() -= baseline;  // x_in_right = x_in_left - (b, 0, 0)
  return right;
}

double camera_radius(const field::RenderModel& model) {
  const Sim3d& work_from_world = model.work_from_world();
  double radius_work = 0.0;
  for (const field::ModelView& view : model.model().views)
    radius_work = std::max(radius_work, (work_from_world * camera_center(view.cam_from_world)).norm());
  return radius_work / work_from_world.scale;
}

StereoPair sample_stereo_pair(const field::RenderModel& model, const Camera& camera, std::uint64_t seed,
                              std::uint64_t index, const BaselineRange& baseline, const PosePairOptions& options) {
  options.check();
  ADF_CHECK(baseline.min > 0.0 && baseline.max >= baseline.min, "baseline range");
  const double unit = baseline.radius_fraction ? camera_radius(model) : 1.0;
  // One draw of sample_pose_pair gives the left camera (its frame i; its frame j, estimated on a
  // 2 x 2 grid, is not used): the flow sampler's code, so the same stream gives the same camera.
  PosePairOptions one_draw = options;
  one_draw.max_attempts = 1;
  one_draw.overlap_grid = 2;
  StereoPair best;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    const std::uint64_t stream = index + static_cast<std::uint64_t>(attempt) * kStereoAttemptStride;
    const PosePair left = sample_pose_pair(model, camera, seed, stream, one_draw);
    Pcg32 rng(seed, stream + kStereoBaselineStream);
    const double b = unit * (baseline.min + (baseline.max - baseline.min) * rng.next_double());
    StereoPair sample;
    sample.baseline = b;
    sample.pair.cam_from_world_i = left.cam_from_world_i;
    sample.pair.cam_from_world_j = right_cam_from_world(left.cam_from_world_i, b);
    sample.pair.source_view = left.source_view;
    sample.pair.overlap = estimate_overlap(model, camera, sample.pair.cam_from_world_i, sample.pair.cam_from_world_j,
                                           options.overlap_grid);
    if (sample.pair.overlap > best.pair.overlap) best = sample;
    if (sample.pair.overlap >= options.min_overlap) break;
  }
  return best;
}

}  // namespace adf::bake
