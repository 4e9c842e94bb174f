#include "adf/field/stop_rule.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "adf/core/error.h"
#include "adf/field/trainer.h"
#include "analytic_scene.h"
#include "test_fields.h"

namespace adf::field {
namespace {

// Readings one minute apart whose PSNR follows `psnr_at(minutes)`; returns the minute at which
// the rule first reports a plateau (0: never within `minutes`).
template <typename F>
int plateau_minute(const StopRuleOptions& options, int minutes, F psnr_at) {
  PlateauRule rule(options);
  for (int m = 1; m <= minutes; ++m)
    if (rule.add({static_cast<double>(m), m * 100, psnr_at(static_cast<double>(m)), psnr_at(static_cast<double>(m))}))
      return m;
  return 0;
}

TEST(PlateauRule, NeverStopsWhileThePsnrStillRisesFast) {
  // +1 dB a minute: over the window of a third of the time that is >= 1 dB, far above 0.15.
  EXPECT_EQ(plateau_minute({}, 30, [](double m) { return 20.0 + m; }), 0);
  // A logarithmic rise (the usual training curve) gains log10(3/2)*k over the window; with k = 2
  // that is 0.35 dB at every time, so it never plateaus either.
  EXPECT_EQ(plateau_minute({}, 30, [](double m) { return 20.0 + 2.0 * std::log10(m); }), 0);
}

TEST(PlateauRule, StopsAtAFlatCurveButNotBeforeMinMinutes) {
  StopRuleOptions options;
  options.min_minutes = 5.0;
  // Flat from the start: the first reading with a base (minute 2: base minute 1) has gained
  // nothing, but min_minutes holds it until minute 5.
  EXPECT_EQ(plateau_minute(options, 30, [](double) { return 25.0; }), 5);
  options.enabled = false;
  EXPECT_EQ(plateau_minute(options, 30, [](double) { return 25.0; }), 0);
}

TEST(PlateauRule, MeasuresTheGainOverTheLatestShareOfTheTime) {
  // Rises 1 dB a minute until minute 9, then flat. At minute m the base is the latest reading at
  // or before 2m/3: at minute 12 the base is minute 8 (gain 1 dB), at 13 it is 8 (1 dB), at 14
  // it is 9 (0 dB): the first plateau.
  const auto curve = [](double m) { return 20.0 + std::min(m, 9.0); };
  EXPECT_EQ(plateau_minute({}, 30, curve), 14);
  PlateauRule rule;
  EXPECT_TRUE(std::isnan(rule.last_gain_db()));
  rule.add({1.0, 10, 20.0, 30.0});
  EXPECT_TRUE(std::isnan(rule.last_gain_db()));  // no reading at or before 2/3 min yet
  rule.add({3.0, 30, 21.0, 30.5});
  EXPECT_DOUBLE_EQ(rule.last_gain_db(), 1.0);
}

TEST(PlateauRule, NoPlateauWhileEitherYardstickGains) {
  // The fox's pattern: held-out PSNR falling, training PSNR rising 0.3 dB a minute (>= 0.3 dB
  // over a third of the time from minute 3 on): no plateau.
  EXPECT_EQ(plateau_minute({}, 20, [](double m) { return 25.0 + 0.3 * m; }), 0);
  PlateauRule fox;
  for (int m = 1; m <= 20; ++m)
    EXPECT_FALSE(fox.add({static_cast<double>(m), m * 100, 25.0 + 0.3 * m, 28.0 - 0.1 * m})) << m;
  // The second synth seed's: training PSNR flat, held-out PSNR rising 0.3 dB a minute.
  PlateauRule synth;
  for (int m = 1; m <= 20; ++m)
    EXPECT_FALSE(synth.add({static_cast<double>(m), m * 100, 37.45, 36.0 + 0.3 * m})) << m;
  // Both flat from minute 9: the base of minute m is minute floor(2m/3), >= 9 from minute 14.
  PlateauRule both;
  int stopped = 0;
  for (int m = 1; m <= 20 && stopped == 0; ++m) {
    const double t = std::min(m, 9);
    if (both.add({static_cast<double>(m), m * 100, 30.0 + 0.3 * t, 28.0 + 0.3 * t})) stopped = m;
  }
  EXPECT_EQ(stopped, 14);
  // Without held-out views (NaN) the training PSNR alone decides.
  PlateauRule alone;
  stopped = 0;
  for (int m = 1; m <= 20 && stopped == 0; ++m)
    if (alone.add({static_cast<double>(m), m * 100, 30.0 + 0.3 * std::min(m, 9),
                   std::numeric_limits<double>::quiet_NaN()}))
      stopped = m;
  EXPECT_EQ(stopped, 14);
}

TEST(StopRuleOptions, RejectsNonsense) {
  StopRuleOptions options;
  options.check_minutes = 0.0;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.min_gain_db = -1.0;
  EXPECT_THROW(options.check(), InputError);
  options = {};
  options.window = 1.0;
  EXPECT_THROW(options.check(), InputError);
}

TrainOptions timed_options(double minutes) {
  TrainOptions o;
  o.minutes = minutes;
  o.target_samples_per_step = 1 << 14;
  o.threads = 2;
  o.seed = 7;
  o.holdout = 4;
  o.stop.check_minutes = 0.01;  // readings every 0.6 s
  o.stop.min_minutes = 0.0;
  o.stop.probe_rays = 1024;     // the untrained field marches every cell: keep the readings cheap
  return o;
}

TEST(TrainerStopRule, StopsAtAPlateauAndRecordsWhy) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const test::AnalyticScene a = test::make_analytic_scene(12, 32, 24);
  // A gain no field reaches in a fraction of a second: the rule must stop at its first reading
  // with a base (the third), long before the 1-minute budget.
  TrainOptions options = timed_options(1.0);
  options.stop.min_gain_db = 100.0;
  Trainer trainer(a.scene, adf::test::trainable_test_config(), options);
  const TrainResult result = trainer.train();
  EXPECT_EQ(result.stop_reason, StopReason::Plateau);
  EXPECT_TRUE(result.yardstick_held_out);
  ASSERT_GE(result.readings.size(), 2u);
  EXPECT_LT(result.train_seconds, 60.0);  // the budget: Plateau means it stopped before it
  for (const StopReading& r : result.readings) {
    EXPECT_GT(r.held_out_psnr, 5.0);  // a real PSNR of the held-out views
    EXPECT_GT(r.train_psnr, 5.0);
  }
  EXPECT_GT(result.probe_seconds, 0.0);
}

TEST(TrainerStopRule, WithoutTheRuleTrainsTheWholeBudget) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const test::AnalyticScene a = test::make_analytic_scene(12, 32, 24);
  TrainOptions options = timed_options(0.05);  // 3 s
  options.stop.min_gain_db = 100.0;
  options.stop.enabled = false;
  Trainer trainer(a.scene, adf::test::trainable_test_config(), options);
  const TrainResult result = trainer.train();
  EXPECT_EQ(result.stop_reason, StopReason::Budget);
  EXPECT_GE(result.train_seconds, 3.0);
  EXPECT_FALSE(result.readings.empty());  // read with the rule off too, for metrics.json
  EXPECT_EQ(stop_reason_name(result.stop_reason), std::string("budget"));
}

}  // namespace
}  // namespace adf::field
