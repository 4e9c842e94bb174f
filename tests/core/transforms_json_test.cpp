#include "adf/core/transforms_json.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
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

void write_tiny_png(const fs::path& path, int w = 4, int h = 3) {
  fs::create_directories(path.parent_path());
  write_png(path, Image8(w, h));
}

Rigid3d test_pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Rigid3d pose;
  pose.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  pose.translation = t;
  return pose;
}

// The message of the InputError `f` throws (fails the test when it throws none).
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

// A frame with an identity camera-to-world matrix and the given file_path.
std::string frame_json(const std::string& file_path, const std::string& extra = "") {
  return R"({"file_path": ")" + file_path + R"(", )" + extra +
         R"("transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})";
}

void expect_same_camera(const Camera& a, const Camera& b) {
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  // Exact: nlohmann writes doubles in their shortest round-trip form.
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.k1, b.k1);
  EXPECT_EQ(a.k2, b.k2);
  EXPECT_EQ(a.k3, b.k3);
  EXPECT_EQ(a.k4, b.k4);
  EXPECT_EQ(a.p1, b.p1);
  EXPECT_EQ(a.p2, b.p2);
}

Scene round_trip_scene(const fs::path& dir) {
  Scene scene;
  Camera opencv;
  opencv.model = CameraModel::OpenCV;
  opencv.width = 64, opencv.height = 48;
  opencv.fx = 70.5, opencv.fy = 71.25, opencv.cx = 31.7, opencv.cy = 24.1;
  opencv.k1 = 0.05, opencv.k2 = -0.01, opencv.p1 = 0.001, opencv.p2 = -0.002;
  Camera full = opencv;
  full.model = CameraModel::FullOpenCV;
  full.k3 = 0.003;
  Camera fisheye = opencv;
  fisheye.model = CameraModel::OpenCVFisheye;
  fisheye.p1 = fisheye.p2 = 0.0;
  fisheye.k3 = 0.002, fisheye.k4 = -0.001;
  Camera pinhole = opencv;
  pinhole.model = CameraModel::Pinhole;
  pinhole.k1 = pinhole.k2 = pinhole.p1 = pinhole.p2 = 0.0;
  scene.cameras = {opencv, full, fisheye, pinhole};
  for (int i = 0; i < 8; ++i) {
    View v;
    v.name = "images/" + std::to_string(i) + ".png";
    v.image_path = dir / v.name;
    v.camera_index = i % 4;
    v.cam_from_world = test_pose(0.3 * i + 0.1, Eigen::Vector3d(1, 2, 3 - i), Eigen::Vector3d(0.5 * i, -1.0, 2.0 + i));
    write_tiny_png(v.image_path);
    scene.views.push_back(v);
  }
  scene.aabb_scale = 4;
  return scene;
}

TEST(TransformsJson, WriteReadRoundTripPerFrameIntrinsics) {
  const fs::path dir = test::temp_dir("scene");
  const Scene scene = round_trip_scene(dir);
  write_transforms_json(dir / "transforms.json", scene);
  const Scene back = read_transforms_json(dir / "transforms.json");
  ASSERT_EQ(back.views.size(), scene.views.size());
  ASSERT_EQ(back.cameras.size(), scene.cameras.size());
  EXPECT_EQ(back.aabb_scale, 4.0);
  for (std::size_t i = 0; i < scene.views.size(); ++i) {
    EXPECT_EQ(back.views[i].name, scene.views[i].name);
    EXPECT_EQ(back.views[i].image_path, scene.views[i].image_path);
    // 1e-9: the SVD re-orthonormalisation and the OpenGL flip change the pose at 1e-15.
    EXPECT_LT(max_pose_difference(back.views[i].cam_from_world, scene.views[i].cam_from_world), 1e-9);
    expect_same_camera(back.camera_of(static_cast<int>(i)), scene.camera_of(static_cast<int>(i)));
  }
}

TEST(TransformsJson, WriteReadRoundTripSharedCamera) {
  const fs::path dir = test::temp_dir("scene");
  Scene scene = round_trip_scene(dir);
  scene.cameras.resize(1);
  for (View& v : scene.views) v.camera_index = 0;
  write_transforms_json(dir / "transforms.json", scene);
  const std::string text = read_text_file(dir / "transforms.json");
  EXPECT_NE(text.find("\"fl_x\""), std::string::npos);
  EXPECT_EQ(text.find("\"k3\""), std::string::npos) << "zero distortion keys are not written";
  const Scene back = read_transforms_json(dir / "transforms.json");
  ASSERT_EQ(back.cameras.size(), 1u);
  expect_same_camera(back.cameras[0], scene.cameras[0]);
}

TEST(TransformsJson, OpenGlPoseConvention) {
  // A camera at (0, 0, 5) looking down -z (OpenGL identity rotation): in OpenCV axes it looks at
  // the origin, which lies 5 in front of it.
  const fs::path dir = test::temp_dir("scene");
  write_tiny_png(dir / "a.png");
  write_file(dir / "transforms.json", R"({"fl_x": 10, "w": 4, "h": 3, "frames": [
      {"file_path": "a.png", "transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,5],[0,0,0,1]]}]})");
  const Scene s = read_transforms_json(dir / "transforms.json");
  const Eigen::Vector3d origin_in_cam = s.views[0].cam_from_world * Eigen::Vector3d::Zero();
  // 1e-12: exact arithmetic on small integers.
  EXPECT_NEAR(origin_in_cam.z(), 5.0, 1e-12);
  const Eigen::Vector3d up_in_cam = s.views[0].cam_from_world * Eigen::Vector3d(0, 1, 0);
  EXPECT_LT(up_in_cam.y(), 0.0) << "world +y (up in the image) is -y in OpenCV axes";
}

TEST(TransformsJson, PerFrameOverridesAndGrouping) {
  const fs::path dir = test::temp_dir("scene");
  for (const char* n : {"a.png", "b.png", "c.png"}) write_tiny_png(dir / n);
  write_file(dir / "transforms.json",
             R"({"camera_angle_x": 1.0, "w": 4, "h": 3, "k1": 0.1, "frames": [)" + frame_json("a.png") + "," +
                 frame_json("b.png", R"("fl_x": 7, "cx": 1.5, )") + "," + frame_json("c.png") + "]}");
  const Scene s = read_transforms_json(dir / "transforms.json");
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.views[0].camera_index, s.views[2].camera_index);
  EXPECT_NE(s.views[0].camera_index, s.views[1].camera_index);
  const Camera& shared = s.camera_of(0);
  const Camera& own = s.camera_of(1);
  // 1e-12: one tan() of a double.
  EXPECT_NEAR(shared.fx, 0.5 * 4 / std::tan(0.5), 1e-12);
  EXPECT_EQ(shared.fy, shared.fx);
  EXPECT_EQ(shared.cx, 2.0);
  EXPECT_EQ(shared.cy, 1.5);
  EXPECT_EQ(shared.model, CameraModel::OpenCV);
  EXPECT_EQ(own.fx, 7.0) << "frame fl_x replaces the top-level camera_angle_x";
  EXPECT_EQ(own.cx, 1.5);
  EXPECT_EQ(own.k1, 0.1) << "top-level keys the frame does not give still apply";
}

TEST(TransformsJson, SizeFromFirstImageAndCameraAngleY) {
  const fs::path dir = test::temp_dir("scene");
  write_tiny_png(dir / "a.png", 10, 20);
  write_file(dir / "transforms.json",
             R"({"camera_angle_x": 0.8, "camera_angle_y": 1.2, "frames": [)" + frame_json("a.png") + "]}");
  const Scene s = read_transforms_json(dir / "transforms.json");
  EXPECT_EQ(s.cameras[0].width, 10);
  EXPECT_EQ(s.cameras[0].height, 20);
  // 1e-12: one tan() of a double.
  EXPECT_NEAR(s.cameras[0].fy, 0.5 * 20 / std::tan(0.6), 1e-12);
  EXPECT_EQ(s.cameras[0].model, CameraModel::Pinhole);
}

TEST(TransformsJson, CameraModels) {
  const fs::path dir = test::temp_dir("scene");
  write_tiny_png(dir / "a.png");
  const auto read_with = [&](const std::string& keys) {
    write_file(dir / "transforms.json", R"({"fl_x": 5, "w": 4, "h": 3, )" + keys + R"("frames": [)" + frame_json("a.png") + "]}");
    return read_transforms_json(dir / "transforms.json").cameras.at(0);
  };
  const Camera fisheye = read_with(R"("camera_model": "OPENCV_FISHEYE", "k1": 0.1, "k2": 0.2, "k3": 0.3, "k4": 0.4, )");
  EXPECT_EQ(fisheye.model, CameraModel::OpenCVFisheye);
  EXPECT_EQ(fisheye.k4, 0.4);
  EXPECT_EQ(read_with(R"("k1": 0.1, "k3": 0.01, )").model, CameraModel::FullOpenCV);
  EXPECT_EQ(read_with(R"("camera_model": "OPENCV", )").model, CameraModel::OpenCV);
  EXPECT_EQ(read_with(R"("camera_model": "PINHOLE", )").model, CameraModel::Pinhole);
  EXPECT_NE(input_error_of([&] { read_with(R"("camera_model": "EQUIRECTANGULAR", )"); }).find("EQUIRECTANGULAR"),
            std::string::npos);
  EXPECT_NE(input_error_of([&] { read_with(R"("camera_model": "OPENCV_FISHEYE", "p1": 0.1, )"); }).find(": p1: "),
            std::string::npos);
  EXPECT_NE(input_error_of([&] { read_with(R"("camera_model": "PINHOLE", "k1": 0.1, )"); }).find(": k1: "),
            std::string::npos);
}

TEST(TransformsJson, NoExtensionFilePath) {
  const fs::path dir = test::temp_dir("scene");
  write_tiny_png(dir / "train" / "r_0.png");
  write_file(dir / "transforms_train.json", R"({"camera_angle_x": 0.69, "frames": [)" + frame_json("./train/r_0") + "]}");
  const Scene s = read_transforms_json(dir / "transforms_train.json");
  EXPECT_EQ(s.views[0].image_path, dir / "train" / "r_0.png");
  EXPECT_EQ(s.views[0].name, "./train/r_0");
}

// Each bad input ends in an InputError whose one-line message names the file and the field.
struct BadJsonCase {
  const char* name;
  std::string json;
  std::vector<std::string> expected_parts;
};

TEST(TransformsJson, BadInputErrors) {
  const fs::path dir = test::temp_dir("scene");
  write_tiny_png(dir / "a.png");
  const std::string good_frame = frame_json("a.png");
  const std::vector<BadJsonCase> cases = {
      {"malformed", "{\n  \"fl_x\": 5,\n  \"frames\": [}\n", {"line 3, column", "malformed JSON"}},
      {"nan", "{\"fl_x\": 5, \"frames\": [{\"file_path\": \"a.png\",\n \"transform_matrix\": [[NaN,0,0,0]]}]}",
       {"line 2, column", "NaN"}},
      {"overflow", "{\"fl_x\": 5, \"frames\": [{\"file_path\": \"a.png\",\n \"transform_matrix\": [[1e999,0,0,0]]}]}",
       {"line 2, column 24", "overflow", "1e999"}},
      {"no frames", R"({"fl_x": 5, "w": 4, "h": 3, "frames": []})", {": frames: ", "no frames"}},
      {"frames missing", R"({"fl_x": 5, "w": 4, "h": 3})", {": frames: ", "expected an array"}},
      {"3 rows", R"({"fl_x": 5, "w": 4, "h": 3, "frames": [)" + good_frame + "," +
                     R"({"file_path": "a.png", "transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]})",
       {": frames[1].transform_matrix: expected 4x4, got 3 rows"}},
      {"short row", R"({"fl_x": 5, "w": 4, "h": 3, "frames": [{"file_path": "a.png", "transform_matrix": [[1,0,0,0],[0,1,0],[0,0,1,0],[0,0,0,1]]}]})",
       {"frames[0].transform_matrix[1]: expected 4x4, row 1 has 3 entries"}},
      {"string entry", R"({"fl_x": 5, "w": 4, "h": 3, "frames": [{"file_path": "a.png", "transform_matrix": [[1,0,0,"x"],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})",
       {"frames[0].transform_matrix[0][3]: expected a number, got string"}},
      {"not rigid", R"({"fl_x": 5, "w": 4, "h": 3, "frames": [{"file_path": "a.png", "transform_matrix": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})",
       {"frames[0].transform_matrix: expected a rigid"}},
      {"no matrix", R"({"fl_x": 5, "w": 4, "h": 3, "frames": [{"file_path": "a.png"}]})",
       {"frames[0].transform_matrix: missing"}},
      {"no file_path", R"({"fl_x": 5, "w": 4, "h": 3, "frames": [{"transform_matrix": []}]})",
       {"frames[0].file_path: expected a string"}},
      {"missing image", R"({"fl_x": 5, "w": 4, "h": 3, "frames": [)" + good_frame + "," + frame_json("gone.jpg") + "," +
                            frame_json("gone2.jpg") + "]}",
       {": frames[1].file_path: image 'gone.jpg' not found", "2 of 3 views", "--skip-missing-images"}},
      {"no intrinsics", R"({"w": 4, "h": 3, "frames": [)" + good_frame + "]}",
       {": frames[0]: missing intrinsics: expected fl_x or camera_angle_x"}},
      {"non-numeric top", R"({"fl_x": "five", "w": 4, "h": 3, "frames": [)" + good_frame + "]}",
       {": fl_x: expected a number, got string \"five\""}},
      {"non-numeric frame", R"({"fl_x": 5, "w": 4, "h": 3, "frames": [)" + frame_json("a.png", R"("cy": [1], )") + "]}",
       {": frames[0].cy: expected a number, got array"}},
      {"fractional width", R"({"fl_x": 5, "w": 4.5, "h": 3, "frames": [)" + good_frame + "]}",
       {": w: expected a positive whole number"}},
      {"bad angle", R"({"camera_angle_x": 4, "w": 4, "h": 3, "frames": [)" + good_frame + "]}",
       {": camera_angle_x: expected a field of view"}},
      {"bad aabb", R"({"fl_x": 5, "aabb_scale": -1, "frames": [)" + good_frame + "]}", {": aabb_scale: expected a positive"}},
  };
  for (const BadJsonCase& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path path = dir / "transforms.json";
    write_file(path, c.json);
    const std::string msg = input_error_of([&] { read_transforms_json(path); });
    EXPECT_EQ(msg.rfind(path.string() + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    for (const std::string& part : c.expected_parts) EXPECT_NE(msg.find(part), std::string::npos) << msg;
  }
}

TEST(TransformsJson, MissingFileAndUnreadableImage) {
  const fs::path dir = test::temp_dir("scene");
  EXPECT_NE(input_error_of([&] { read_transforms_json(dir / "none.json"); }).find("none.json: file does not exist"),
            std::string::npos);
  write_file(dir / "broken.png", "this is not a PNG");
  // Without w/h the reader opens the image for its size, which fails.
  write_file(dir / "transforms.json", R"({"fl_x": 5, "frames": [)" + frame_json("broken.png") + "]}");
  EXPECT_NE(input_error_of([&] { read_transforms_json(dir / "transforms.json"); }).find("broken.png: unreadable image"),
            std::string::npos);
}

TEST(TransformsJson, SkipMissingImages) {
  const fs::path dir = test::temp_dir("scene");
  write_tiny_png(dir / "a.png");
  write_file(dir / "transforms.json", R"({"fl_x": 5, "frames": [)" + frame_json("gone.png", R"("fl_x": 9, )") + "," +
                                          frame_json("a.png") + "]}");
  const Scene s = read_transforms_json(dir / "transforms.json", MissingImages::Skip);
  ASSERT_EQ(s.views.size(), 1u);
  EXPECT_EQ(s.views[0].name, "a.png");
  EXPECT_EQ(s.skipped_images, std::vector<std::string>{"gone.png"});
  ASSERT_EQ(s.cameras.size(), 1u) << "a dropped frame contributes no camera";
  EXPECT_EQ(s.cameras[0].fx, 5.0);
  EXPECT_EQ(s.cameras[0].width, 4) << "w read from the remaining image";

  write_file(dir / "transforms.json", R"({"fl_x": 5, "frames": [)" + frame_json("gone.png") + "]}");
  EXPECT_NE(input_error_of([&] { read_transforms_json(dir / "transforms.json", MissingImages::Skip); })
                .find("no view has its image"),
            std::string::npos);
}

}  // namespace
}  // namespace adf
