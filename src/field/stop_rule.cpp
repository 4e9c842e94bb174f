#include "adf/field/stop_rule.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "adf/core/error.h"
#include "adf/field/field_renderer.h"

namespace adf::field {

void StopRuleOptions::check() const {
  if (!(check_minutes > 0.0)) throw_input_error("train options", "--stop-check-minutes", "expected > 0");
  if (!(min_minutes >= 0.0)) throw_input_error("train options", "--stop-min-minutes", "expected >= 0");
  if (!(window > 0.0 && window < 1.0)) throw_input_error("train options", "stop window", "expected in (0, 1)");
  if (!(min_gain_db >= 0.0)) throw_input_error("train options", "--stop-min-gain", "expected >= 0 dB");
  if (probe_rays < 64) throw_input_error("train options", "probe_rays", "expected >= 64");
}

PlateauRule::PlateauRule(const StopRuleOptions& options)
    : options_(options), last_gain_db_(std::numeric_limits<double>::quiet_NaN()) {}

bool PlateauRule::add(const StopReading& reading) {
  readings_.push_back(reading);
  // The latest earlier reading at or before (1 - window) of the elapsed time.
  const double before = (1.0 - options_.window) * reading.minutes;
  const StopReading* base = nullptr;
  for (const StopReading& r : readings_)
    if (r.minutes <= before) base = &r;
  if (base == nullptr) return false;
  last_gain_db_ = reading.train_psnr - base->train_psnr;
  if (!std::isnan(reading.held_out_psnr) && !std::isnan(base->held_out_psnr))
    last_gain_db_ = std::max(last_gain_db_, reading.held_out_psnr - base->held_out_psnr);
  return options_.enabled && reading.minutes >= options_.min_minutes && last_gain_db_ < options_.min_gain_db;
}

HeldOutProbe::HeldOutProbe(const Scene& scene, const std::vector<int>& views, int rays, std::uint64_t seed) {
  std::vector<std::int64_t> first(views.size() + 1, 0);
  for (size_t k = 0; k < views.size(); ++k) {
    const Camera& c = scene.camera_of(views[k]);
    first[k + 1] = first[k] + static_cast<std::int64_t>(c.width) * c.height;
  }
  if (views.empty() || first.back() == 0) return;
  Pcg32 rng(seed, 0x5709);
  std::vector<RayGenerator> generators;
  for (int v : views) generators.emplace_back(scene.camera_of(v), scene.views[v].cam_from_world, scene.work_from_world);
  for (int k = 0; k < rays; ++k) {
    const auto pixel = static_cast<std::int64_t>(
        (static_cast<std::uint64_t>(rng.next_u32()) * static_cast<std::uint64_t>(first.back())) >> 32);
    const auto view = static_cast<size_t>(std::upper_bound(first.begin(), first.end(), pixel) - first.begin() - 1);
    const int w = scene.camera_of(views[view]).width;
    const auto local = pixel - first[view];
    const int x = static_cast<int>(local % w), y = static_cast<int>(local / w);
    rays_.push_back(generators[view].pixel_center_ray(x, y));
    targets_.push_back(scene.images[static_cast<size_t>(views[view])].color(x, y));
  }
}

double HeldOutProbe::psnr(const Model& model) const {
  std::vector<RenderedRay> out;
  render_rays(RenderModel::borrow(model), rays_, out);
  double sse = 0.0;
  for (size_t k = 0; k < out.size(); ++k) sse += static_cast<double>((out[k].rgb - targets_[k]).squaredNorm());
  return psnr_of_mse(sse / (3.0 * static_cast<double>(std::max<size_t>(1, out.size()))));
}

double psnr_of_mse(double mse) { return mse > 0.0 ? -10.0 * std::log10(mse) : 99.0; }

const char* stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::Steps: return "steps";
    case StopReason::Budget: return "budget";
    case StopReason::Plateau: return "plateau";
  }
  return "?";
}

}  // namespace adf::field
