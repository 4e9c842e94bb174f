#pragma once
// How many samples a live ray marches in its next wavefront round (field_renderer.cpp and the
// hybrid renderer). A round's network evaluation is shared by all live rays of a tile, and a
// ray's samples past its early termination within a round are wasted: on a sharp surface the
// transmittance falls from 1 to 1e-4 in a handful of samples, so fixed rounds of 32 would
// evaluate mostly samples nobody uses.
//
// The next round asks for what the last round's optical-depth rate says is left to the cut-off,
// with a 25% margin, within [min_samples, max_samples]:
//   wanted = 1.25 * (ln(1 / transmittance_min) - od) / (d_od / n_last),  od = -ln(T_after).
// A ray that gained no optical depth (empty space) asks for max_samples. Results do not depend
// on it: a ray's march resumes exactly where it stopped, only the batching changes.
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace adf::field {

inline int next_round_samples(float transmittance_before, float transmittance_after, int n_last,
                              float transmittance_min, int min_samples, int max_samples) {
  if (n_last <= 0 || !(transmittance_after > 0.0f) || !(transmittance_before > transmittance_after))
    return transmittance_after > 0.0f ? max_samples : min_samples;
  const float od = -std::log(transmittance_after);
  const float od_max = -std::log(transmittance_min);
  const float rate = std::log(transmittance_before / transmittance_after) / static_cast<float>(n_last);
  const float wanted = 1.25f * std::max(0.0f, od_max - od) / rate;
  if (!(wanted < static_cast<float>(max_samples))) return max_samples;
  return std::clamp(static_cast<int>(std::ceil(wanted)), min_samples, max_samples);
}

// The same with the rate of the round's last sample (optical depth last_optical_depth) when it
// has any (>= 1e-3): a ray entering a surface meets rising density, so its last sample's rate
// is the current one, while the round's mean averages in the empty samples in front and asks
// for too many (measured, adf_render_bench on the 5-minute synth model: 26.4 instead of 28.0
// evaluated samples per ray, 1.09x the rays/s). An emptier last sample keeps the round's mean.
inline int next_round_samples_from_last(float transmittance_before, float transmittance_after, int n_last,
                                        float last_optical_depth, float transmittance_min, int min_samples,
                                        int max_samples) {
  if (n_last > 0 && last_optical_depth >= 1e-3f && transmittance_after > 0.0f)
    return next_round_samples(transmittance_after * std::exp(last_optical_depth), transmittance_after, 1,
                              transmittance_min, min_samples, max_samples);
  return next_round_samples(transmittance_before, transmittance_after, n_last, transmittance_min, min_samples,
                            max_samples);
}

// Samples each of `live_rays` rays asks for at least so that a round fills one network block of
// block_size samples: the kernels run whole blocks, so the last rounds of a tile, when a few
// rays are left, would otherwise pay a full block for a handful of samples. Used by the
// trainer (the renderers showed no gain above this VM's noise: their tiles' last rounds are
// cheap); like the round size itself it changes only the batching.
inline int block_fill_share(std::size_t live_rays, int block_size) {
  if (live_rays == 0) return 0;
  const auto n = static_cast<std::size_t>(block_size);
  return static_cast<int>((n + live_rays - 1) / live_rays);
}

}  // namespace adf::field
