#include "adf/core/colmap.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "support/test_support.h"

namespace adf {
namespace {

namespace fs = std::filesystem;

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// Largest entry-wise difference of two poses (a plain loop: GCC 12 warns falsely on Eigen's
// AVX-512 reductions of 4x4 matrices).
double max_pose_difference(const Rigid3d& a, const Rigid3d& b) {
  double d = 0.0;
  for (int r = 0; r < 3; ++r) {
    d = std::max(d, std::abs(a.translation[r] - b.translation[r]));
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.rotation(r, c) - b.rotation(r, c)));
  }
  return d;
}

template <typename F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

Camera make_camera(CameraModel model, int i) {
  Camera c;
  c.model = model;
  c.width = 64 + i;
  c.height = 48;
  c.fx = 70.5 + i;
  const bool one_focal = model == CameraModel::SimplePinhole || model == CameraModel::SimpleRadial ||
                         model == CameraModel::Radial;
  c.fy = one_focal ? c.fx : 71.25 + i;
  c.cx = 31.7, c.cy = 24.1;
  if (model != CameraModel::SimplePinhole && model != CameraModel::Pinhole) c.k1 = 0.01 * (i + 1);
  if (model == CameraModel::Radial || model == CameraModel::OpenCV || model == CameraModel::FullOpenCV ||
      model == CameraModel::OpenCVFisheye)
    c.k2 = -0.002;
  if (model == CameraModel::OpenCV || model == CameraModel::FullOpenCV) c.p1 = 0.001, c.p2 = -0.0015;
  if (model == CameraModel::FullOpenCV || model == CameraModel::OpenCVFisheye) c.k3 = 0.0007;
  if (model == CameraModel::OpenCVFisheye) c.k4 = -0.0003;
  return c;
}

// One camera of every supported model, two views per camera, a few points; images on disk.
Scene every_model_scene(const fs::path& image_dir) {
  Scene scene;
  const CameraModel models[] = {CameraModel::SimplePinhole, CameraModel::Pinhole, CameraModel::SimpleRadial,
                                CameraModel::Radial,        CameraModel::OpenCV,  CameraModel::FullOpenCV,
                                CameraModel::OpenCVFisheye};
  for (int i = 0; i < 7; ++i) scene.cameras.push_back(make_camera(models[i], i));
  for (int i = 0; i < 14; ++i) {
    View v;
    v.name = "img_" + std::string(1, static_cast<char>('a' + i)) + ".png";  // sorted order = view order
    v.image_path = image_dir / v.name;
    v.camera_index = i % 7;
    v.cam_from_world.rotation =
        Eigen::AngleAxisd(0.4 * i - 2.0, Eigen::Vector3d(1.0, -0.5, 0.25 * i).normalized()).toRotationMatrix();
    v.cam_from_world.translation = Eigen::Vector3d(0.1 * i, -2.0, 3.0 + 0.5 * i);
    scene.views.push_back(v);
    write_png(v.image_path, Image8(4, 3));
  }
  scene.points = {{1.0, 2.0, 3.0}, {-0.5, 0.25, 1e-3}, {1e5, -7.0, 0.1}};
  scene.point_views = {{0, 3, 13}, {}, {7}};  // the tracks: which views see each point
  return scene;
}

void expect_same_scene(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    SCOPED_TRACE("camera " + std::to_string(i));
    const Camera &x = a.cameras[i], &y = b.cameras[i];
    EXPECT_EQ(x.model, y.model);
    EXPECT_EQ(x.width, y.width);
    EXPECT_EQ(x.height, y.height);
    // Exact: binary doubles, and %.17g text, both round-trip every double.
    EXPECT_EQ(x.colmap_params(), y.colmap_params());
    EXPECT_EQ(x.fy, y.fy);
  }
  ASSERT_EQ(a.views.size(), b.views.size());
  for (std::size_t i = 0; i < a.views.size(); ++i) {
    EXPECT_EQ(a.views[i].name, b.views[i].name);
    EXPECT_EQ(a.views[i].image_path, b.views[i].image_path);
    EXPECT_EQ(a.views[i].camera_index, b.views[i].camera_index);
    // 1e-9: the rotation goes through a quaternion (rounding at 1e-16).
    EXPECT_LT(max_pose_difference(a.views[i].cam_from_world, b.views[i].cam_from_world), 1e-9);
  }
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.point_views, b.point_views);
}

TEST(Colmap, TextRoundTripEveryModel) {
  const fs::path dir = test::temp_dir("capture");
  const Scene scene = every_model_scene(dir / "images");
  write_colmap_model(dir / "sparse" / "0", scene, /*binary=*/false);
  EXPECT_TRUE(fs::exists(dir / "sparse" / "0" / "points3D.txt"));
  const Scene back = read_colmap_model(dir / "sparse" / "0", dir / "images");
  EXPECT_EQ(back.format, SceneFormat::ColmapText);
  expect_same_scene(scene, back);
}

TEST(Colmap, BinaryRoundTripEveryModel) {
  const fs::path dir = test::temp_dir("capture");
  const Scene scene = every_model_scene(dir / "images");
  write_colmap_model(dir / "sparse" / "0", scene, /*binary=*/true);
  const Scene back = read_colmap_model(dir / "sparse" / "0", dir / "images");
  EXPECT_EQ(back.format, SceneFormat::ColmapBinary);
  expect_same_scene(scene, back);
}

TEST(Colmap, BinaryLayoutByteCounts) {
  // The record sizes of COLMAP's reconstruction_io.cc: a PINHOLE camera is 4+4+8+8+4*8 bytes, an
  // image without points 4+7*8+4+(name+NUL)+8, a point without track 8+24+3+8+8.
  const fs::path dir = test::temp_dir("capture");
  Scene scene;
  scene.cameras = {make_camera(CameraModel::Pinhole, 0)};
  View v;
  v.name = "abc.png";
  scene.views = {v};
  scene.points = {{1, 2, 3}};
  write_colmap_model(dir, scene, true);
  EXPECT_EQ(fs::file_size(dir / "cameras.bin"), 8u + 24u + 32u);
  EXPECT_EQ(fs::file_size(dir / "images.bin"), 8u + 64u + 8u + 8u);
  EXPECT_EQ(fs::file_size(dir / "points3D.bin"), 8u + 43u + 8u);
}

TEST(Colmap, ReadsColmapWrittenText) {
  // As COLMAP writes it: comments, ids not contiguous, a POINTS2D line with observations and one
  // empty, images listed out of name order, points with tracks.
  const fs::path dir = test::temp_dir("capture");
  write_png(dir / "images" / "a.jpg", Image8(4, 3));
  write_png(dir / "images" / "b.jpg", Image8(4, 3));
  write_file(dir / "sparse" / "cameras.txt",
             "# Camera list with one line of data per camera:\n# Number of cameras: 2\n"
             "7 SIMPLE_RADIAL 3072 2304 2559.81 1536 1152 -0.0218531\n"
             "3 PINHOLE 640 480 500 501 320 240\n");
  write_file(dir / "sparse" / "images.txt",
             "# Image list with two lines of data per image:\n"
             "12 0.7071067811865476 0 0.7071067811865476 0 1 2 3 3 b.jpg\n"
             "\n"
             "5 1 0 0 0 0 0 0 7 a.jpg\n"
             "2362.39 248.498 58396 1784.7 268.254 59027\n");
  write_file(dir / "sparse" / "points3D.txt", "# 3D point list\n63390 1.67241 0.292931 0.609726 115 121 122 1.33927 16 6542 15 7345\n"
             "63391 1 2 3 115 121 122 0.5 12 6542 5 7345 12 11\n");
  const Scene s = read_colmap_model(dir / "sparse", dir / "images");
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[0].model, CameraModel::Pinhole) << "cameras keep the order of their ids";
  EXPECT_EQ(s.cameras[1].k1, -0.0218531);
  ASSERT_EQ(s.views.size(), 2u);
  EXPECT_EQ(s.views[0].name, "a.jpg");
  EXPECT_EQ(s.views[0].camera_index, 1);
  EXPECT_EQ(s.views[1].camera_index, 0);
  // 1e-12: a 90 degree quaternion given to 16 digits.
  EXPECT_NEAR(s.views[1].cam_from_world.rotation(0, 2), 1.0, 1e-12);
  EXPECT_EQ(s.views[1].cam_from_world.translation, Eigen::Vector3d(1, 2, 3));
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[0], Eigen::Vector3d(1.67241, 0.292931, 0.609726));
  // Tracks map image ids to views: ids 16 and 15 are not in the model; 12 (b.jpg, seen twice)
  // and 5 (a.jpg) are views 1 and 0.
  ASSERT_EQ(s.point_views.size(), 2u);
  EXPECT_EQ(s.point_views[0], std::vector<int>{});
  EXPECT_EQ(s.point_views[1], (std::vector<int>{0, 1}));
}

// Any whitespace istream >> skips separates the fields of an image line, not only spaces and
// tabs; NAME is still the rest of the line, spaces included (a fuzz finding:
// tests/fuzz/regressions/colmap_text/).
TEST(Colmap, ImageLineFieldsSeparatedByAnyWhitespace) {
  const fs::path dir = test::temp_dir("whitespace");
  write_file(dir / "sparse" / "cameras.txt", "3 PINHOLE 640 480 500 501 320 240\n");
  write_file(dir / "sparse" / "images.txt", "5 1 0 0 0\f0\v0 0 3\f my photo.jpg \r\n\n");
  write_file(dir / "sparse" / "points3D.txt", "");
  const Scene s = read_colmap_model(dir / "sparse", dir / "images", MissingImages::Ignore);
  ASSERT_EQ(s.views.size(), 1u);
  EXPECT_EQ(s.views[0].name, "my photo.jpg");
}

TEST(Colmap, BadInputErrors) {
  const fs::path dir = test::temp_dir("capture");
  const fs::path model = dir / "sparse" / "0";
  write_png(dir / "images" / "a.jpg", Image8(4, 3));
  const std::string good_image = "1 1 0 0 0 0 0 0 1 a.jpg\n\n";
  const auto error_for = [&](const std::string& cameras, const std::string& images) {
    fs::remove_all(model);
    write_file(model / "cameras.txt", cameras);
    write_file(model / "images.txt", images);
    return input_error_of([&] { read_colmap_model(model, dir / "images"); });
  };
  const std::string cams = (model / "cameras.txt").string(), imgs = (model / "images.txt").string();
  std::string msg = error_for("1 FOV 64 48 50 32 24 0.1\n", good_image);
  EXPECT_EQ(msg.rfind(cams + ": line 1: camera 1: unsupported camera model 'FOV'", 0), 0u) << msg;
  msg = error_for("1 FULL_OPENCV 64 48 50 50 32 24 0 0 0 0 0 0.5 0 0\n", good_image);
  EXPECT_NE(msg.find("camera 1: params[9..11]"), std::string::npos) << msg;
  msg = error_for("1 PINHOLE 64 48 50 50 32\n", good_image);
  EXPECT_NE(msg.find("expected 4 parameters"), std::string::npos) << msg;
  msg = error_for("1 PINHOLE 64 48 50 fifty 32 24\n", good_image);
  EXPECT_EQ(msg, cams + ": line 1: expected PARAMS[1] to be a number, got 'fifty'");
  msg = error_for("1 PINHOLE 64 48 50 50 32 24\n", "1 1 0 0 0 0 0 0 9 a.jpg\n\n");
  EXPECT_EQ(msg.rfind(imgs + ": image 1 (a.jpg): camera_id 9 is not in", 0), 0u) << msg;
  msg = error_for("1 PINHOLE 64 48 50 50 32 24\n", good_image + "2 1 0 0 0 0 0 0 1 gone.jpg\n\n");
  EXPECT_EQ(msg.rfind(imgs + ": image 2 (gone.jpg): image 'gone.jpg' not found", 0), 0u) << msg;
  EXPECT_NE(msg.find("1 of 2 views"), std::string::npos) << msg;
  msg = error_for("1 PINHOLE 64 48 50 50 32 24\n", "1 1 0 0 0 0 0 1 a.jpg\n\n");
  EXPECT_NE(msg.find("line 1: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME"), std::string::npos) << msg;
  msg = error_for("1 PINHOLE 64 48 50 50 32 24\n", "# nothing\n");
  EXPECT_NE(msg.find("no images"), std::string::npos) << msg;
  msg = input_error_of([&] { read_colmap_model(dir / "nowhere", dir / "images"); });
  EXPECT_NE(msg.find("not a COLMAP model"), std::string::npos) << msg;
}

TEST(Colmap, SkipMissingImages) {
  const fs::path dir = test::temp_dir("capture");
  write_png(dir / "images" / "a.jpg", Image8(4, 3));
  write_file(dir / "m" / "cameras.txt", "1 PINHOLE 4 3 5 5 2 1.5\n");
  write_file(dir / "m" / "images.txt", "1 1 0 0 0 0 0 0 1 a.jpg\n\n2 1 0 0 0 0 0 0 1 b.jpg\n\n");
  write_file(dir / "m" / "points3D.txt", "1 0 0 5 0 0 0 0.5 2 0 1 0\n");
  const Scene s = read_colmap_model(dir / "m", dir / "images", MissingImages::Skip);
  ASSERT_EQ(s.views.size(), 1u);
  EXPECT_EQ(s.skipped_images, std::vector<std::string>{"b.jpg"});
  // The point's track loses the dropped view.
  ASSERT_EQ(s.point_views.size(), 1u);
  EXPECT_EQ(s.point_views[0], std::vector<int>{0});
}

TEST(Colmap, BinaryBadInputErrors) {
  const fs::path dir = test::temp_dir("capture");
  const Scene scene = every_model_scene(dir / "images");
  const fs::path model = dir / "model";
  write_colmap_model(model, scene, true);

  // Truncate images.bin inside the 4th image record.
  const std::string images = read_text_file(model / "images.bin");
  const std::size_t record = 64 + std::string("img_a.png").size() + 1 + 8;
  write_file(model / "images.bin", images.substr(0, 8 + 3 * record + 20));
  std::string msg = input_error_of([&] { read_colmap_model(model, dir / "images"); });
  EXPECT_EQ(msg.rfind((model / "images.bin").string() + ": byte ", 0), 0u) << msg;
  EXPECT_NE(msg.find("truncated file: ended while reading image 3 of 14 (qvec)"), std::string::npos) << msg;

  // A count larger than the file holds: 3 points of 43 bytes and tracks of 3 + 0 + 1 (image id,
  // point2D index) pairs end at byte 8 + 3 * 51 + 4 * 8 = 193.
  std::string points = read_text_file(model / "points3D.bin");
  points[1] = 1;  // 3 + 256 points announced
  write_file(model / "points3D.bin", points);
  write_file(model / "images.bin", images);
  msg = input_error_of([&] { read_colmap_model(model, dir / "images"); });
  EXPECT_NE(msg.find("points3D.bin: byte 193: truncated file: ended while reading point 3 of 259 (id)"), std::string::npos) << msg;

  // An unknown model id (7 = FOV) in cameras.bin: the first camera's model_id is at byte 12.
  std::string cameras = read_text_file(model / "cameras.bin");
  cameras[12] = 7;
  write_file(model / "cameras.bin", cameras);
  msg = input_error_of([&] { read_colmap_model(model, dir / "images"); });
  EXPECT_EQ(msg, (model / "cameras.bin").string() +
                     ": camera 1: unsupported camera model id 7 (FOV): expected one of SIMPLE_PINHOLE, PINHOLE, "
                     "SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV, OPENCV_FISHEYE");
}

}  // namespace
}  // namespace adf
