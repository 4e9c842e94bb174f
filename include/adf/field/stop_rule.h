#pragma once
// When training stops (adf train, adf run): at the step budget, at the time budget, or once its
// yardsticks have stopped improving within that budget.
//
// The yardsticks, read every check_minutes (with the rule off too: the readings are recorded):
// the training loss (its PSNR, a running mean over the steps since the last reading) and, when
// the scene holds views out, the held-out PSNR (HeldOutProbe: a fixed sample of their pixels,
// rendered by the field as it trains). Training has plateaued at a reading when it has run at
// least min_minutes and neither yardstick gained min_gain_db since the last reading that was at
// most (1 - window) of the elapsed time ago: the gain over the latest `window` share of the time
// (1/3 by default: 8 minutes in, the gain since about 5.3). A field that still gains fast in
// either never stops. Both, because each alone would end training while the labels still improve
// (docs/benchmarks.md, "Label quality" and "Validation"): on the fox the held-out PSNR of the
// validation pairs fell from 2 minutes on while their labels improved until 8 minutes; on the
// second synth seed the training PSNR gained < 0.1 dB from 6 to 8 minutes while the labels'
// > 3 px share halved.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "adf/core/random.h"
#include "adf/core/rays.h"
#include "adf/core/scene.h"
#include "adf/field/model.h"

namespace adf::field {

struct StopRuleOptions {
  bool enabled = true;         // false: the budget alone
  double check_minutes = 1.0;  // between readings of the yardstick
  double min_minutes = 2.0;    // never plateaued before
  double window = 1.0 / 3.0;   // share of the elapsed time the gain is measured over
  double min_gain_db = 0.15;   // less gain than this over the window: plateaued
  int probe_rays = 4096;       // held-out pixels the probe renders (a fixed sample: readings compare the same pixels)
  void check() const;          // InputError naming the option
};

// A reading of the yardstick.
struct StopReading {
  double minutes = 0.0;
  std::int64_t step = 0;
  double train_psnr = 0.0;  // of the mean training loss since the previous reading
  double held_out_psnr = std::numeric_limits<double>::quiet_NaN();  // NaN: no view held out
};

// The plateau test above over the readings so far (pure: the trainer's clock stays outside).
class PlateauRule {
 public:
  explicit PlateauRule(const StopRuleOptions& options = {});
  // Adds a reading; returns true when training has plateaued at it.
  bool add(const StopReading& reading);
  const std::vector<StopReading>& readings() const { return readings_; }
  // The larger yardstick gain over the window at the latest reading (NaN before there is one).
  double last_gain_db() const { return last_gain_db_; }

 private:
  StopRuleOptions options_;
  std::vector<StopReading> readings_;
  double last_gain_db_;
};

// PSNR of the field on a fixed random sample of held-out pixels (pixel centres), rendered with
// the reference renderer (render_rays) from the model as it trains (RenderModel::borrow). The
// sample is drawn once, from `seed`, uniformly over the held-out views' pixels.
class HeldOutProbe {
 public:
  HeldOutProbe(const Scene& scene, const std::vector<int>& views, int rays, std::uint64_t seed);
  bool empty() const { return rays_.empty(); }
  double psnr(const Model& model) const;

 private:
  std::vector<Ray> rays_;
  std::vector<Eigen::Vector3f> targets_;
};

// PSNR of a mean squared error on [0, 1] colours (99 dB for an exact match).
double psnr_of_mse(double mse);

// Why training stopped, as metrics.json records it.
enum class StopReason { Steps, Budget, Plateau };
const char* stop_reason_name(StopReason reason);  // "steps", "budget", "plateau"

}  // namespace adf::field
