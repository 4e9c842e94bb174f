#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "adf/bake/dataset_writer.h"
#include "adf/bake/flow_from_depth.h"
#include "adf/bake/flow_io.h"
#include "adf/bake/masks.h"
#include "adf/core/atomic_file.h"
#include "bake_test_model.h"
#include "support/test_support.h"

namespace adf::bake {
namespace {

Eigen::MatrixXd read_matrix(const nlohmann::json& j) {
  Eigen::MatrixXd m(j.size(), j[0].size());
  for (size_t r = 0; r < j.size(); ++r)
    for (size_t c = 0; c < j[r].size(); ++c) m(static_cast<int>(r), static_cast<int>(c)) = j[r][c].get<double>();
  return m;
}

TEST(Bake, ManifestDepthAndPosesReproduceTheWrittenFlow) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const field::Model& model = test::tiny_bake_model();
  const auto dir = test::temp_dir("bake");
  BakeOptions o;
  o.pairs = 2;
  o.seed = 11;
  o.bake.num_foreground = 0;
  const BakeSummary s = bake_dataset(model, "tiny-model", dir, o);
  EXPECT_EQ(s.baked, 2);
  const nlohmann::json manifest = nlohmann::json::parse(read_text_file(dir / "manifest.json"));
  EXPECT_EQ(manifest["format"]["name"], kDatasetFormatName);
  EXPECT_EQ(manifest["format"]["version"], kDatasetFormatVersion);
  EXPECT_EQ(manifest["seed"], 11);
  EXPECT_FLOAT_EQ(manifest["thresholds"]["occ"].get<float>(), 0.3f);
  EXPECT_FLOAT_EQ(manifest["thresholds"]["mb"].get<float>(), 3.0f);
  ASSERT_EQ(manifest["pairs"].size(), 2u);
  size_t checked = 0;
  for (const auto& e : manifest["pairs"]) {
    EXPECT_EQ(e["id"].get<std::string>().size(), 6u);
    const int w = e["width"], h = e["height"];
    EXPECT_EQ(w, model.cameras[0].width);
    const Eigen::Matrix3d K = read_matrix(e["K_i"]);
    Camera cam;
    cam.width = w, cam.height = h;
    cam.fx = K(0, 0), cam.fy = K(1, 1), cam.cx = K(0, 2), cam.cy = K(1, 2);
    const Rigid3d ci = Rigid3d::from_matrix(read_matrix(e["cam_from_world_i"]));
    const Rigid3d cj = Rigid3d::from_matrix(read_matrix(e["cam_from_world_j"]));
    const ImageF depth = read_image_float(dir / e["files"]["depth_i"].get<std::string>());
    const DepthReprojection rep = flow_from_depth(depth, cam, cam, ci, cj);
    const FlowField flo = read_flow_flo(dir / e["files"]["flow_flo"].get<std::string>());
    const FlowField kitti = read_flow_kitti_png(dir / e["files"]["flow_kitti"].get<std::string>());
    // Format 3: one single-channel file a mask, every channel named Y (OpenCV reads only R, G, B, A, Y).
    EXPECT_EQ(depth.channel_names, std::vector<std::string>{kDatasetExrChannel});
    ASSERT_EQ(e["files"]["masks"].size(), static_cast<size_t>(kMaskChannels));
    const auto read_mask = [&](const char* name) {
      const ImageF m = read_image_float(dir / e["files"]["masks"][name].get<std::string>());
      EXPECT_EQ(m.channel_names, std::vector<std::string>{kDatasetExrChannel}) << name;
      EXPECT_EQ(m.width, w) << name;
      return m;
    };
    const ImageF valid_mask = read_mask("valid"), ao = read_mask("AO"), ssim = read_mask("M_ssim"),
                 conf = read_mask("M_conf"), dc = read_mask("M_dc"), mb = read_mask("M_mb");
    ASSERT_EQ(flo.width, w);
    // The stored channels alone give the validity (no foreground here); M_mb is the .flo's.
    std::vector<float> m_mb(static_cast<size_t>(w) * h);
    FlowField has_flow = flo;
    has_flow.ensure_valid_mask();
    motion_boundary_map(w, h, flo.uv, has_flow.valid, m_mb);
    const MaskThresholds th;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool has = std::isfinite(depth.at(x, y));
        EXPECT_EQ(flo.is_valid(x, y), has);
        if (!has) continue;
        ++checked;
        // 1e-3 px: the same float32 depth reprojected in double both times.
        EXPECT_NEAR(flo.u(x, y), rep.flow.u(x, y), 1e-3f);
        EXPECT_NEAR(flo.v(x, y), rep.flow.v(x, y), 1e-3f);
        const bool valid = valid_mask.at(x, y) > 0.5f;
        EXPECT_EQ(kitti.is_valid(x, y), valid);
        EXPECT_EQ(mb.at(x, y), m_mb[static_cast<size_t>(y) * w + x]);
        EXPECT_EQ(valid, ao.at(x, y) < th[Mask::kOcc] && ssim.at(x, y) < th[Mask::kSsim] &&
                             conf.at(x, y) < th[Mask::kConf] && dc.at(x, y) < th[Mask::kDc] &&
                             mb.at(x, y) < th[Mask::kMb])
            << x << "," << y;
        if (valid && std::abs(flo.u(x, y)) < 500.0f && std::abs(flo.v(x, y)) < 500.0f) {
          EXPECT_NEAR(kitti.u(x, y), flo.u(x, y), 1.0f / 128.0f + 1e-4f);  // KITTI's 1/64 px rounding
          EXPECT_NEAR(kitti.v(x, y), flo.v(x, y), 1.0f / 128.0f + 1e-4f);
        }
      }
    const auto& st = e["statistics"];
    EXPECT_GE(st["valid_fraction"].get<double>(), 0.0);
    EXPECT_LE(st["valid_fraction"].get<double>(), 1.0);
    EXPECT_TRUE(st.contains("mean_AO") && st.contains("mean_M_ssim") && st.contains("mean_M_mb") &&
                st.contains("quality"));
  }
  EXPECT_GT(checked, 0u) << "the tiny model rendered no surface at all";
}

}  // namespace
}  // namespace adf::bake
