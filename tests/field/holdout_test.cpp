#include "adf/field/holdout.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "adf/core/error.h"
#include "adf/field/checkpoint_file.h"
#include "adf/field/trainer.h"
#include "analytic_scene.h"
#include "support/test_support.h"
#include "test_fields.h"

namespace adf::field {
namespace {

TEST(Holdout, NaturalOrderComparesDigitRunsByValue) {
  EXPECT_TRUE(natural_less("frame_9.png", "frame_10.png"));
  EXPECT_FALSE(natural_less("frame_10.png", "frame_9.png"));
  EXPECT_TRUE(natural_less("0009.jpg", "0010.jpg"));
  EXPECT_TRUE(natural_less("a2b", "a10"));
  EXPECT_TRUE(natural_less("img", "img1"));
  // Equal by value: the text decides, so the order stays strict and total.
  EXPECT_NE(natural_less("a01", "a1"), natural_less("a1", "a01"));
  EXPECT_FALSE(natural_less("x", "x"));
}

// Cameras looking down +z (world = camera axes) from x = spacing * k, the focus 5 units ahead:
// a sideways step of `spacing` moves the image by focal * spacing / 5 px.
HoldoutViews line_of_cameras(int n, double spacing, double focal_px) {
  HoldoutViews v;
  v.focus_world = Eigen::Vector3d(0.0, 0.0, 5.0);
  for (int k = 0; k < n; ++k) {
    v.names.push_back("frame_" + std::to_string(k) + ".png");
    v.cam_from_world.push_back({Eigen::Matrix3d::Identity(), Eigen::Vector3d(-spacing * k, 0.0, 0.0)});
    v.focal_px.push_back(focal_px);
    v.size_px.emplace_back(640.0, 480.0);
  }
  return v;
}

TEST(Holdout, EstimatedMotionCountsParallaxAndRotation) {
  HoldoutViews v = line_of_cameras(2, 0.1, 500.0);
  // Every point of the plane z = 5 moves by focal * 0.1 / 5 under a sideways step: exact.
  EXPECT_NEAR(estimated_motion_px(v, 0, 1), 500.0 * 0.1 / 5.0, 1e-9);
  // Turning by 0.02 rad in place moves a pixel at normalised x by about focal * 0.02 * (1 + x^2);
  // the grid's median point sits at |x| ~ 0.26 (6.6% more), hence the 10% tolerance.
  v.cam_from_world[1] = {Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d::Zero()};
  EXPECT_NEAR(estimated_motion_px(v, 0, 1), 500.0 * 0.02, 500.0 * 0.02 * 0.1);
  // Turned away by 180 degrees: the plane is behind camera j.
  v.cam_from_world[1] = {Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d::Zero()};
  EXPECT_TRUE(std::isinf(estimated_motion_px(v, 0, 1)));
}

// A camera orbiting the focus point (a video around an object): the turn and the step cancel at
// the focus, so the image moves far less than focal * (angle + step / distance) = 2 * focal *
// angle. At 0.05 rad, 5 units away, the median grid point moves ~1.6 px (second order in the
// angle and the offset from the focus); the bound 0.2 * focal * angle = 5 px leaves room.
TEST(Holdout, EstimatedMotionOfAnOrbitIsSmall) {
  HoldoutViews v = line_of_cameras(2, 0.0, 500.0);
  const double angle = 0.05;
  const Eigen::Matrix3d world_from_cam1 = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d centre1 = v.focus_world + world_from_cam1 * Eigen::Vector3d(0.0, 0.0, -5.0);
  v.cam_from_world[1] = {world_from_cam1.transpose(), -(world_from_cam1.transpose() * centre1)};
  EXPECT_LT(estimated_motion_px(v, 0, 1), 0.2 * 500.0 * angle);
  EXPECT_GT(estimated_motion_px(v, 0, 1), 0.0);
}

// Listed shuffled, the pairs still come from capture order: block b's middle view and its
// successor (a step moves 10 px; the predecessor moves as much, the successor wins the tie).
TEST(Holdout, PairsAreEachBlocksMiddleViewAndItsNeighbour) {
  const HoldoutViews line = line_of_cameras(20, 0.1, 500.0);
  HoldoutViews listed = line;
  for (int k = 0; k < 20; ++k) {
    const auto at = static_cast<size_t>((k * 7) % 20);  // 7 is coprime with 20: a permutation
    listed.names[at] = line.names[static_cast<size_t>(k)];
    listed.cam_from_world[at] = line.cam_from_world[static_cast<size_t>(k)];
  }
  const auto index_of = [&](int k) {
    return static_cast<int>(std::find(listed.names.begin(), listed.names.end(), line.names[static_cast<size_t>(k)]) -
                            listed.names.begin());
  };
  const HoldoutSelection s = select_holdout(listed, 0, 8);
  // Blocks [0, 8), [8, 16), [16, 20): the third is too short to hold its middle pair (16 + 4 > 19).
  ASSERT_EQ(s.pairs.size(), 2u);
  EXPECT_EQ(s.pairs[0].i, index_of(3));
  EXPECT_EQ(s.pairs[0].j, index_of(4));
  EXPECT_TRUE(s.pairs[0].consecutive);
  // The focus is 5 deep in every camera of the line: a step moves the plane there by 10 px.
  EXPECT_NEAR(s.pairs[0].motion_px, 500.0 * 0.1 / 5.0, 1e-9);
  EXPECT_EQ(s.pairs[1].i, index_of(11));
  EXPECT_EQ(s.pairs[1].j, index_of(12));
  EXPECT_EQ(std::count(s.held_out.begin(), s.held_out.end(), true), 4);
}

// A dense video: a step moves 2 px, below kMinPairMotionPx, so j is two frames on (4 px).
TEST(Holdout, PairsMoveAtLeastTheMinimumMotion) {
  const HoldoutSelection s = select_holdout(line_of_cameras(16, 0.1, 100.0), 0, 8);
  ASSERT_EQ(s.pairs.size(), 2u);
  EXPECT_EQ(s.pairs[0].i, 3);
  EXPECT_EQ(s.pairs[0].j, 5);
  EXPECT_FALSE(s.pairs[0].consecutive);
  EXPECT_NEAR(s.pairs[0].motion_px, 100.0 * 0.2 / 5.0, 1e-9);
  // Nothing moves enough: the view that moves most.
  const HoldoutSelection tiny = select_holdout(line_of_cameras(8, 0.001, 100.0), 0, 8);
  ASSERT_EQ(tiny.pairs.size(), 1u);
  EXPECT_EQ(tiny.pairs[0].j, 7);
}

// Names that do not follow the camera path (two cameras interleaved): the successor in name order
// is far away, the nearest view is two names on.
TEST(Holdout, NamesOffThePathStillGiveTheNearestView) {
  HoldoutViews v = line_of_cameras(12, 0.1, 500.0);
  for (int k = 0; k < 12; ++k)
    v.cam_from_world[static_cast<size_t>(k)].translation.y() = k % 2 == 0 ? -3.0 : 3.0;
  const HoldoutSelection s = select_holdout(v, 0, 6);
  ASSERT_EQ(s.pairs.size(), 2u);
  EXPECT_EQ(s.pairs[0].i, 2);
  EXPECT_EQ(s.pairs[0].j, 4);  // 0 and 4 are as near; after i in capture order first
  EXPECT_FALSE(s.pairs[0].consecutive);
  EXPECT_EQ(s.pairs[1].i, 8);
  EXPECT_EQ(s.pairs[1].j, 10);
}

TEST(Holdout, CombinesWithEveryKthViewAndChecksItsOptions) {
  const HoldoutViews v = line_of_cameras(16, 0.1, 500.0);
  const HoldoutSelection s = select_holdout(v, 5, 8);
  ASSERT_EQ(s.pairs.size(), 2u);  // (3, 4) and (11, 12)
  for (int k : {0, 5, 10, 15, 3, 4, 11, 12}) EXPECT_TRUE(s.held_out[static_cast<size_t>(k)]) << k;
  EXPECT_EQ(std::count(s.held_out.begin(), s.held_out.end(), true), 8);
  EXPECT_THROW(select_holdout(v, 1, 0), InputError);
  EXPECT_THROW(select_holdout(v, 0, 3), InputError);
  EXPECT_THROW(select_holdout(v, 0, -1), InputError);
  EXPECT_TRUE(select_holdout(v, 0, 0).pairs.empty());
}

// The trainer keeps the pairs' views out, and the checkpoint records the pairs; a checkpoint
// from before hold-out pairs loads with none, and a pair naming a view that does not exist is an
// error naming the field.
TEST(Holdout, TrainerRecordsPairsInTheCheckpoint) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const test::AnalyticScene a = test::make_analytic_scene(12, 24, 18);
  TrainOptions o;
  o.steps = 2;
  o.target_samples_per_step = 1 << 12;
  o.threads = 2;
  o.holdout_pairs = 6;
  Trainer trainer(a.scene, test::trainable_test_config(), o);
  ASSERT_EQ(trainer.model().holdout_pairs.size(), 2u);
  EXPECT_EQ(trainer.holdout_views().size(), 4u);
  EXPECT_EQ(trainer.training_views().size(), 8u);
  for (const HoldoutPair& p : trainer.model().holdout_pairs) EXPECT_GE(p.motion_px, kMinPairMotionPx);
  trainer.train();
  const auto dir = test::temp_dir("holdout_model");
  save_model(dir, trainer.model());
  const Model loaded = load_model(dir);
  EXPECT_EQ(loaded.holdout_pairs, trainer.model().holdout_pairs);
  for (const HoldoutPair& p : loaded.holdout_pairs)
    EXPECT_TRUE(loaded.views[static_cast<size_t>(p.i)].holdout && loaded.views[static_cast<size_t>(p.j)].holdout);

  const auto path = dir / "model.adf";
  CheckpointFile file = read_checkpoint_file(path);
  nlohmann::json h = nlohmann::json::parse(file.header_json);
  h.erase("holdout_pairs");
  file.header_json = h.dump();
  write_checkpoint_file(path, file);
  EXPECT_TRUE(load_model(dir).holdout_pairs.empty());
  h["holdout_pairs"] = nlohmann::json::array({{{"i", 0}, {"j", 99}}});
  file.header_json = h.dump();
  write_checkpoint_file(path, file);
  try {
    load_model(dir);
    FAIL() << "a pair naming view 99 of 12 loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holdout_pairs[0]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace adf::field
