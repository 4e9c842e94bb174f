#include "adf/bake/pose_pairs.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "adf/bake/bake_pair.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "bake_test_model.h"
#include "support/test_support.h"

namespace adf::bake {
namespace {

std::vector<PosePair> parse(const std::string& text) {
  const auto path = test::temp_dir("pairs") / "pairs.json";
  write_text_atomically(path, text);
  return read_pairs_file(path, test::tiny_bake_model());
}

TEST(PosePairs, SamplingIsDeterministicPerIndexAndWithinRanges) {
  const field::Model& model = test::tiny_bake_model();
  const field::RenderModel& render = test::tiny_bake_render_model();
  const Camera camera = bake_camera(model.cameras[0], 0, 0);
  PosePairOptions o;
  const PosePair a = sample_pose_pair(render, camera, 5, 2, o);
  const PosePair b = sample_pose_pair(render, camera, 5, 2, o);
  const PosePair c = sample_pose_pair(render, camera, 5, 3, o);
  EXPECT_EQ(a.cam_from_world_i.matrix(), b.cam_from_world_i.matrix());  // same stream, same draws
  EXPECT_EQ(a.cam_from_world_j.matrix(), b.cam_from_world_j.matrix());
  EXPECT_NE(a.cam_from_world_i.matrix(), c.cam_from_world_i.matrix());
  // 1e-9: double rounding of composed rotations.
  EXPECT_LT((a.cam_from_world_i.rotation * a.cam_from_world_i.rotation.transpose() - Eigen::Matrix3d::Identity()).norm(),
            1e-9);
  const Eigen::Matrix3d rel = a.cam_from_world_j.rotation * a.cam_from_world_i.rotation.transpose();
  const double angle_deg = Eigen::AngleAxisd(rel).angle() * 180.0 / M_PI;
  EXPECT_GE(angle_deg, o.min_rotation_deg - 1e-6);  // 1e-6 deg: acos rounding
  EXPECT_LE(angle_deg, o.max_rotation_deg + 1e-6);
  // The working-frame distance between the centres lies in the translation range.
  const double d = model.work_from_world.scale *
                   (camera_center(a.cam_from_world_j) - camera_center(a.cam_from_world_i)).norm();
  EXPECT_GE(d, o.min_translation - 1e-9);  // 1e-9: double rounding
  EXPECT_LE(d, o.max_translation + 1e-9);
  EXPECT_GE(a.overlap, 0.0);
}

TEST(PosePairs, PairsFileReadsViewIndicesAndMatrices) {
  const field::Model& model = test::tiny_bake_model();
  const std::vector<PosePair> pairs = parse(
      R"([{"i": 1, "j": 2}, {"cam_from_world_i": [[1,0,0,0],[0,1,0,0],[0,0,1,-2],[0,0,0,1]],
           "cam_from_world_j": [[1,0,0,0.1],[0,1,0,0],[0,0,1,-2],[0,0,0,1]]}])");
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].cam_from_world_i.matrix(), model.views[1].cam_from_world.matrix());
  EXPECT_EQ(pairs[0].cam_from_world_j.matrix(), model.views[2].cam_from_world.matrix());
  EXPECT_EQ(pairs[1].cam_from_world_j.translation, Eigen::Vector3d(0.1, 0.0, -2.0));
}

TEST(PosePairs, PairsFileErrorsAreInputErrors) {
  EXPECT_THROW(parse("not json"), InputError);
  EXPECT_THROW(parse(R"([{"i": 1e999, "j": 1}])"), InputError);  // nlohmann's out_of_range, found by fuzzing
  EXPECT_THROW(parse("{}"), InputError);
  EXPECT_THROW(parse("[]"), InputError);
  EXPECT_THROW(parse(R"([{"i": 0, "j": 99}])"), InputError);
  EXPECT_THROW(parse(R"([{"i": 0}])"), InputError);
  EXPECT_THROW(parse(R"([{"cam_from_world_i": [[1,0,0],[0,1,0],[0,0,1]], "cam_from_world_j": []}])"), InputError);
  EXPECT_THROW(parse(R"([{"cam_from_world_i": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]],
                          "cam_from_world_j": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}])"),
               InputError);
  try {
    parse(R"([{"i": 1, "j": 2}, {"i": -1, "j": 0}])");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("[1].i"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace adf::bake
