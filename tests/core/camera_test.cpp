#include "adf/core/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "adf/core/error.h"

namespace adf {
namespace {

// Realistic coefficients for each model at 640x480 (moderate phone-lens distortion).
std::vector<Camera> all_models() {
  std::vector<Camera> cams;
  auto make = [](CameraModel m, std::vector<double> p) {
    return Camera::from_colmap_params(m, 640, 480, p, "test");
  };
  cams.push_back(make(CameraModel::SimplePinhole, {500, 320, 240}));
  cams.push_back(make(CameraModel::Pinhole, {500, 510, 321, 239}));
  cams.push_back(make(CameraModel::SimpleRadial, {500, 320, 240, -0.12}));
  cams.push_back(make(CameraModel::Radial, {500, 320, 240, -0.1, 0.03}));
  cams.push_back(make(CameraModel::OpenCV, {500, 505, 322, 238, 0.0578, -0.0805, -0.00098, 0.00016}));
  cams.push_back(make(CameraModel::FullOpenCV,
                      {500, 505, 322, 238, -0.2, 0.05, 0.001, -0.0005, -0.01, 0, 0, 0}));
  cams.push_back(make(CameraModel::OpenCVFisheye, {300, 300, 320, 240, 0.05, -0.01, 0.002, -0.0003}));
  return cams;
}

TEST(Camera, ProjectUnprojectRoundTripOverTheImage) {
  for (const Camera& cam : all_models()) {
    SCOPED_TRACE(std::string(camera_model_name(cam.model)));
    double max_err = 0.0;
    for (int v = 0; v <= cam.height; v += 16) {
      for (int u = 0; u <= cam.width; u += 16) {
        const Eigen::Vector2d pixel(u, v);  // includes the image corners
        const Eigen::Vector3d ray = cam.unproject(pixel);
        EXPECT_DOUBLE_EQ(ray.z(), 1.0);
        for (double depth : {0.3, 2.0, 50.0}) {
          const Eigen::Vector2d back = cam.project(ray * depth);
          max_err = std::max(max_err, (back - pixel).norm());
        }
      }
    }
    // 1e-6 px: Newton converges to ~1e-12 in normalised units; 1e-6 px leaves margin for f ~ 500.
    EXPECT_LT(max_err, 1e-6);
  }
}

TEST(Camera, DistortIsIdentityWithoutCoefficients) {
  Camera cam = Camera::from_colmap_params(CameraModel::Pinhole, 100, 80, {90, 91, 50, 40}, "test");
  EXPECT_FALSE(cam.has_distortion());
  const Eigen::Vector2d p = cam.project({0.2, -0.1, 2.0});
  EXPECT_NEAR(p.x(), 90 * 0.1 + 50, 1e-12);   // exact arithmetic up to rounding
  EXPECT_NEAR(p.y(), 91 * -0.05 + 40, 1e-12);
}

TEST(Camera, PixelCentreConvention) {
  // The centre of pixel (u, v) is (u + 0.5, v + 0.5): with cx = w/2 the ray through the centre
  // of the image (between the two middle pixels) is the optical axis.
  Camera cam = Camera::from_colmap_params(CameraModel::Pinhole, 4, 2, {10, 10, 2.0, 1.0}, "test");
  const Eigen::Vector3d r0 = cam.pixel_center_ray(1, 0);
  const Eigen::Vector3d r1 = cam.pixel_center_ray(2, 1);
  EXPECT_NEAR(r0.x(), -0.05, 1e-15);  // (1.5 - 2) / 10
  EXPECT_NEAR(r1.x(), 0.05, 1e-15);   // (2.5 - 2) / 10
  EXPECT_NEAR(r0.y(), -0.05, 1e-15);
  EXPECT_NEAR(r1.y(), 0.05, 1e-15);
}

TEST(Camera, KnownRadialTangentialValue) {
  // Hand-computed OpenCV distortion of (0.1, 0.2): r2 = 0.05,
  // radial = 1 + 0.1*0.05 + 0.01*0.0025 = 1.005025, dx = 2*0.001*0.02 + 0.002*(0.05+0.02) = 0.00018,
  // dy = 0.001*(0.05+0.08) + 2*0.002*0.02 = 0.00021.
  Camera cam;
  cam.model = CameraModel::OpenCV;
  cam.k1 = 0.1, cam.k2 = 0.01, cam.p1 = 0.001, cam.p2 = 0.002;
  const Eigen::Vector2d d = cam.distort({0.1, 0.2});
  EXPECT_NEAR(d.x(), 0.1 * 1.005025 + 0.00018, 1e-15);
  EXPECT_NEAR(d.y(), 0.2 * 1.005025 + 0.00021, 1e-15);
}

TEST(Camera, DownscaleKeepsPixelEdgesAligned) {
  Camera cam = Camera::from_colmap_params(CameraModel::Pinhole, 1080, 1920, {1375, 1374, 554.5, 965.2}, "t");
  const Camera half = cam.downscaled(4);
  EXPECT_EQ(half.width, 270);
  EXPECT_EQ(half.height, 480);
  // A point projecting to pixel coordinate p at full size projects to p / 4 at 1/4 size: the
  // edge of pixel 0 (coordinate 0) stays the edge.
  const Eigen::Vector3d x(0.3, -0.2, 1.7);
  EXPECT_TRUE((cam.project(x) / 4.0 - half.project(x)).norm() < 1e-12);
}

TEST(Camera, ColmapParamsRoundTrip) {
  for (const Camera& cam : all_models()) {
    const Camera back = Camera::from_colmap_params(cam.model, cam.width, cam.height, cam.colmap_params(), "t");
    EXPECT_EQ(back.colmap_params(), cam.colmap_params());
    EXPECT_EQ(camera_model_from_name(camera_model_name(cam.model)), cam.model);
    EXPECT_EQ(camera_model_from_colmap_id(camera_model_colmap_id(cam.model)), cam.model);
  }
}

TEST(Camera, BadParamsAreInputErrors) {
  EXPECT_THROW(Camera::from_colmap_params(CameraModel::Pinhole, 10, 10, {1, 2, 3}, "cameras.txt"), InputError);
  EXPECT_THROW(Camera::from_colmap_params(CameraModel::Pinhole, 10, 10, {1, NAN, 3, 4}, "c"), InputError);
  EXPECT_THROW(Camera::from_colmap_params(CameraModel::Pinhole, 0, 10, {1, 1, 3, 4}, "c"), InputError);
  EXPECT_THROW(Camera::from_colmap_params(CameraModel::FullOpenCV, 10, 10,
                                          {1, 1, 3, 4, 0, 0, 0, 0, 0, 0.1, 0, 0}, "c"),
               InputError);
  try {
    Camera::from_colmap_params(CameraModel::Pinhole, 10, 10, {1, 2, 3}, "cameras.txt: camera 7");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cameras.txt: camera 7"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("expected 4 parameters"), std::string::npos);
  }
}

}  // namespace
}  // namespace adf
