#include "adf/bake/stereo_pairs.h"

#include <gtest/gtest.h>

#include "adf/bake/bake_pair.h"
#include "adf/bake/disparity.h"
#include "adf/bake/flow_from_depth.h"
#include "adf/core/error.h"
#include "adf/core/random.h"
#include "bake_test_model.h"

namespace adf::bake {
namespace {

TEST(StereoPairs, BaselineRangeParsesUnitsAndRejectsBadText) {
  const BaselineRange scene = parse_baseline_range("0.1:0.25", "--baseline");
  EXPECT_EQ(scene.min, 0.1);
  EXPECT_EQ(scene.max, 0.25);
  EXPECT_FALSE(scene.radius_fraction);
  const BaselineRange radii = parse_baseline_range("0.02r:0.08r", "--baseline");
  EXPECT_EQ(radii.min, 0.02);
  EXPECT_EQ(radii.max, 0.08);
  EXPECT_TRUE(radii.radius_fraction);
  EXPECT_EQ(parse_baseline_range("0.5:0.5", "--baseline").max, 0.5);  // a fixed baseline
  for (const char* bad : {"", "0.1", "0.1:", ":0.2", "0.2:0.1", "0.1r:0.2", "0:0.1", "-1:2", "a:b", "1:2:3",
                          "0.1:inf", "0.1rr:0.2r"})
    EXPECT_THROW(parse_baseline_range(bad, "--baseline"), InputError) << bad;
  StereoOptions o;
  EXPECT_NO_THROW(o.check());  // the default parses
  o.baseline = "0.2:0.1";
  EXPECT_THROW(o.check(), InputError);
}

TEST(StereoPairs, APointProjectsToTheSameRowAndItsDisparityIsFocalTimesBaselineOverDepth) {
  const field::Model& model = test::tiny_bake_model();
  const Camera camera = bake_camera(model.cameras[0], 0, 0);
  const Rigid3d left = test::tiny_bake_model().views[2].cam_from_world;
  const double b = 0.37;
  const Rigid3d right = right_cam_from_world(left, b);
  EXPECT_EQ(right.rotation, left.rotation);  // same orientation
  // The right centre lies b along the left camera's x axis (world frame). 1e-12: double rounding.
  const Eigen::Vector3d x_axis = left.rotation.transpose().col(0);
  EXPECT_LT((camera_center(right) - camera_center(left) - b * x_axis).norm(), 1e-12);
  Pcg32 rng(7);
  const Rigid3d world_from_left = left.inverse();
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d x_in_left(rng.next_double() * 4.0 - 2.0, rng.next_double() * 3.0 - 1.5,
                                    0.5 + rng.next_double() * 10.0);
    const Eigen::Vector3d x_world = world_from_left * x_in_left;
    const Eigen::Vector2d p_left = camera.project(left * x_world), p_right = camera.project(right * x_world);
    // 1e-9 px: double rounding of two rigid transforms and a projection.
    EXPECT_NEAR(p_left.y(), p_right.y(), 1e-9);
    EXPECT_NEAR(p_left.x() - p_right.x(), camera.fx * b / x_in_left.z(), 1e-9);
  }
}

TEST(StereoPairs, SamplingIsDeterministicRectifiedAndWithinTheBaselineRange) {
  const field::RenderModel& render = test::tiny_bake_render_model();
  const Camera camera = bake_camera(render.model().cameras[0], 0, 0);
  const double radius = camera_radius(render);
  EXPECT_GT(radius, 0.0);
  const BaselineRange radii = parse_baseline_range("0.05r:0.1r", "--baseline");
  const StereoPair a = sample_stereo_pair(render, camera, 5, 2, radii);
  const StereoPair b = sample_stereo_pair(render, camera, 5, 2, radii);
  const StereoPair c = sample_stereo_pair(render, camera, 5, 3, radii);
  EXPECT_EQ(a.pair.cam_from_world_i.matrix(), b.pair.cam_from_world_i.matrix());  // same stream, same draws
  EXPECT_EQ(a.baseline, b.baseline);
  EXPECT_NE(a.pair.cam_from_world_i.matrix(), c.pair.cam_from_world_i.matrix());
  EXPECT_GE(a.baseline, 0.05 * radius);
  EXPECT_LE(a.baseline, 0.1 * radius);
  EXPECT_EQ(a.pair.cam_from_world_j.matrix(), right_cam_from_world(a.pair.cam_from_world_i, a.baseline).matrix());
  EXPECT_GE(a.pair.overlap, 0.0);
  const StereoPair s = sample_stereo_pair(render, camera, 5, 2, parse_baseline_range("0.2:0.3", "--baseline"));
  EXPECT_GE(s.baseline, 0.2);
  EXPECT_LE(s.baseline, 0.3);
  // The left camera is drawn as a flow pair's frame i: a first draw of the same stream.
  PosePairOptions one;
  one.max_attempts = 1;
  const PosePair flow = sample_pose_pair(render, camera, 5, 2, one);
  if (a.pair.overlap >= PosePairOptions{}.min_overlap) {  // else a later draw was kept
    EXPECT_EQ(flow.cam_from_world_i.matrix(), a.pair.cam_from_world_i.matrix());
    EXPECT_EQ(flow.source_view, a.pair.source_view);
  }
}

TEST(StereoPairs, DisparityFromDepthIsTheAnalyticValueAndMinusTheFlowToTheRightView) {
  Camera camera;
  camera.model = CameraModel::Pinhole;
  camera.width = 40, camera.height = 30;
  camera.fx = camera.fy = 50.0, camera.cx = 20.0, camera.cy = 15.0;
  const Rigid3d left;  // identity
  const double b = 0.25;
  const Rigid3d right = right_cam_from_world(left, b);
  // A tilted plane: z-depth varies across the image; a few pixels have no surface.
  std::vector<float> depth(camera.width * camera.height);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) depth[y * camera.width + x] = 2.0f + 0.05f * x + 0.02f * y;
  depth[5] = std::numeric_limits<float>::infinity();
  depth[6] = 0.0f;
  std::vector<float> disparity(depth.size());
  disparity_from_depth(depth, camera.fx, b, disparity);
  const DepthReprojection rep = flow_from_depth(depth, camera, camera, left, right);
  for (std::size_t p = 0; p < depth.size(); ++p) {
    if (p == 5 || p == 6) {
      EXPECT_TRUE(std::isnan(disparity[p]));
      continue;
    }
    const double exact = 50.0 * 0.25 / static_cast<double>(depth[p]);
    EXPECT_NEAR(disparity[p], exact, 1e-6 * exact);  // 1e-6 relative: float32 storage
    // 1e-4 px: flow_from_depth lifts and projects in double, stores float32 flow of up to 6 px.
    EXPECT_NEAR(rep.flow.uv[2 * p], -disparity[p], 1e-4);
    EXPECT_NEAR(rep.flow.uv[2 * p + 1], 0.0f, 1e-4);
  }
}

}  // namespace
}  // namespace adf::bake
