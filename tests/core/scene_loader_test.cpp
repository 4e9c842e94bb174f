#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>

#include "adf/core/colmap.h"
#include "adf/core/error.h"
#include "adf/core/normalization.h"
#include "adf/core/rays.h"
#include "adf/core/scene.h"
#include "adf/core/transforms_json.h"
#include "support/test_support.h"

namespace adf {
namespace {

namespace fs = std::filesystem;

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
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

// A 4x4 RGBA PNG, written with OpenImageIO directly (adf's write_png writes RGB only): the left
// half opaque red, the right half fully transparent.
void write_rgba_png(const fs::path& path) {
  fs::create_directories(path.parent_path());
  std::vector<std::uint8_t> rgba(4 * 4 * 4, 0);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 2; ++x) {
      std::uint8_t* p = rgba.data() + (y * 4 + x) * 4;
      p[0] = 255, p[3] = 255;
    }
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path.string(), OIIO::ImageSpec(4, 4, 4, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, rgba.data()));
  ASSERT_TRUE(out->close());
}

// A small COLMAP-style scene: 6 cameras on a circle looking at the origin, 8x6 grey images.
Scene small_scene(const fs::path& image_dir) {
  Scene scene;
  Camera c;
  c.width = 8, c.height = 6, c.fx = c.fy = 8, c.cx = 4, c.cy = 3;
  scene.cameras = {c};
  for (int i = 0; i < 6; ++i) {
    const double a = i * 2.0 * 3.141592653589793 / 6;
    const Eigen::Vector3d center(3 * std::cos(a), 3 * std::sin(a), 0.5);
    const Eigen::Vector3d z = (-center).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d world_from_cam;
    world_from_cam << x, z.cross(x), z;
    View v;
    v.name = "v0.png";
    v.name[1] = static_cast<char>('0' + i);
    v.image_path = image_dir / v.name;
    v.cam_from_world = Rigid3d{world_from_cam, center}.inverse();
    scene.views.push_back(v);
    Image8 img(8, 6);
    std::fill(img.rgb.begin(), img.rgb.end(), static_cast<std::uint8_t>(40 * i));
    write_png(v.image_path, img);
  }
  return scene;
}

TEST(SceneLoader, EverySceneForm) {
  const fs::path dir = test::temp_dir("forms");
  // capture/ with images/ and sparse/0 (binary), plus a transforms.json elsewhere.
  const fs::path capture = dir / "capture";
  const Scene scene = small_scene(capture / "images");
  write_colmap_model(capture / "sparse" / "0", scene, true);
  write_transforms_json(capture / "transforms_train.json", scene);
  fs::create_directories(dir / "nerf");
  write_transforms_json(dir / "nerf" / "transforms.json", scene);  // file_path ../capture/images/...
  const fs::path flat = dir / "flat";  // the folder holding cameras/images files and images/
  write_colmap_model(flat, small_scene(flat / "images"), false);
  const fs::path sparse_only = dir / "sparse_only";  // a capture with the model directly in sparse/
  write_colmap_model(sparse_only / "sparse", small_scene(sparse_only / "images"), false);

  SceneLoadOptions options;
  options.load_images = false;
  struct Form {
    fs::path path;
    SceneFormat format;
  };
  const std::vector<Form> forms = {
      {dir / "nerf", SceneFormat::TransformsJson},
      {capture / "transforms_train.json", SceneFormat::TransformsJson},
      {capture / "sparse" / "0", SceneFormat::ColmapBinary},
      {capture / "sparse" / "0" / "", SceneFormat::ColmapBinary},
      {capture, SceneFormat::ColmapBinary},
      {flat, SceneFormat::ColmapText},
      {sparse_only, SceneFormat::ColmapText},
      {sparse_only / "sparse" / "images.txt", SceneFormat::ColmapText},
  };
  for (const Form& f : forms) {
    SCOPED_TRACE(f.path.string());
    const Scene s = load_scene(f.path, options);
    EXPECT_EQ(s.format, f.format);
    ASSERT_EQ(s.views.size(), 6u);
    EXPECT_TRUE(fs::is_regular_file(s.views[0].image_path));
    EXPECT_EQ(s.cameras.size(), 1u);
    EXPECT_TRUE(s.images.empty());
    // 1e-9: the poses went through a file; the scale is 1 / (camera distance 3.04).
    EXPECT_NEAR(s.work_from_world.scale, 1.0 / std::sqrt(9.25), 1e-9);
  }
}

TEST(SceneLoader, BinaryPreferredOverText) {
  const fs::path dir = test::temp_dir("capture");
  Scene scene = small_scene(dir / "images");
  write_colmap_model(dir / "sparse" / "0", scene, true);
  scene.views.pop_back();
  write_colmap_model(dir / "sparse" / "0", scene, false);
  SceneLoadOptions options;
  options.load_images = false;
  const Scene s = load_scene(dir, options);
  EXPECT_EQ(s.format, SceneFormat::ColmapBinary);
  EXPECT_EQ(s.views.size(), 6u);
  EXPECT_EQ(scene_format_name(s.format), "COLMAP binary");
}

TEST(SceneLoader, LoadsImagesAndDownscales) {
  const fs::path dir = test::temp_dir("capture");
  write_colmap_model(dir / "sparse" / "0", small_scene(dir / "images"), false);
  SceneLoadOptions options;
  options.downscale = 2;
  const Scene s = load_scene(dir, options);
  ASSERT_EQ(s.images.size(), 6u);
  EXPECT_EQ(s.downscale, 2);
  EXPECT_EQ(s.cameras[0].width, 4);
  EXPECT_EQ(s.cameras[0].height, 3);
  EXPECT_EQ(s.cameras[0].fx, 4.0);
  EXPECT_EQ(s.images[5].width, 4);
  EXPECT_EQ(s.images[5].pixel(1, 1)[0], 200) << "view 5 is the image filled with 40 * 5";

  options.load_images = false;
  const Scene no_pixels = load_scene(dir, options);
  EXPECT_TRUE(no_pixels.images.empty());
  EXPECT_EQ(no_pixels.cameras[0].width, 4) << "downscale applies without pixels too";
}

TEST(SceneLoader, NerfSyntheticStyle) {
  const fs::path dir = test::temp_dir("lego");
  write_rgba_png(dir / "train" / "r_0.png");
  write_file(dir / "transforms_train.json", R"({"camera_angle_x": 0.6911112070083618, "frames": [
      {"file_path": "./train/r_0", "rotation": 0.012566370614359171,
       "transform_matrix": [[-0.9999, 0.0042, -0.0133, -0.0538], [-0.0140, -0.2997, 0.9539, 3.8455],
                            [0.0, 0.9541, 0.2997, 1.2081], [0.0, 0.0, 0.0, 1.0]]}]})");
  SceneLoadOptions options;
  options.background = Eigen::Vector3f(0.0f, 0.0f, 1.0f);
  const Scene s = load_scene(dir / "transforms_train.json", options);
  ASSERT_EQ(s.views.size(), 1u);
  EXPECT_EQ(s.views[0].image_path, dir / "train" / "r_0.png");
  const Camera& c = s.cameras[0];
  EXPECT_EQ(c.width, 4);
  // 1e-12: one tan() of a double.
  EXPECT_NEAR(c.fx, 0.5 * 4 / std::tan(0.5 * 0.6911112070083618), 1e-12);
  EXPECT_EQ(c.fy, c.fx);
  EXPECT_EQ(c.cx, 2.0);
  EXPECT_EQ(c.cy, 2.0);
  const Image8& img = s.images[0];
  EXPECT_EQ(img.pixel(0, 0)[0], 255);  // opaque red stays red
  EXPECT_EQ(img.pixel(0, 0)[2], 0);
  EXPECT_EQ(img.pixel(3, 0)[0], 0);  // transparent shows the blue background
  EXPECT_EQ(img.pixel(3, 0)[2], 255);
  // The alpha is kept for training over random backgrounds.
  ASSERT_EQ(s.alpha.size(), 1u);
  ASSERT_EQ(s.alpha[0].size(), 16u);
  EXPECT_EQ(s.alpha[0][0], 255);
  EXPECT_EQ(s.alpha[0][3], 0);
  EXPECT_EQ(s.background, Eigen::Vector3f(0.0f, 0.0f, 1.0f));
  // TrainingPixels reports it: the left half (x < 2) is opaque, the right half transparent.
  const TrainingPixels pixels(s, {0});
  EXPECT_TRUE(pixels.has_alpha());
  Pcg32 rng(5, 1);
  for (int i = 0; i < 64; ++i) {
    Ray ray;
    Eigen::Vector3f rgb;
    float alpha = -1.0f;
    pixels.sample(rng, ray, rgb, alpha);
    EXPECT_TRUE(alpha == 0.0f || alpha == 1.0f);
    EXPECT_EQ(rgb, alpha == 1.0f ? Eigen::Vector3f(1, 0, 0) : Eigen::Vector3f(0, 0, 1));
  }
  // Downscaling averages the alpha like the colours.
  options.downscale = 2;
  const Scene half = load_scene(dir / "transforms_train.json", options);
  ASSERT_EQ(half.alpha[0].size(), 4u);
  EXPECT_EQ(half.alpha[0][0], 255);
  EXPECT_EQ(half.alpha[0][1], 0);
}

TEST(SceneLoader, BadInputErrors) {
  const fs::path dir = test::temp_dir("bad");
  EXPECT_EQ(input_error_of([&] { load_scene(dir / "nope"); }), (dir / "nope").string() + ": no such file or folder");
  EXPECT_NE(input_error_of([&] { load_scene(dir); }).find("expected transforms.json, a COLMAP model"), std::string::npos);
  write_file(dir / "transforms_test.json", "{}");
  EXPECT_NE(input_error_of([&] { load_scene(dir); }).find("pass one of transforms_test.json"), std::string::npos);

  // Image size disagreeing with the intrinsics: both sizes named.
  const fs::path capture = dir / "capture";
  Scene scene = small_scene(capture / "images");
  scene.cameras[0].width = 10;
  write_colmap_model(capture / "sparse" / "0", scene, true);
  const std::string msg = input_error_of([&] { load_scene(capture); });
  EXPECT_EQ(msg, (capture / "images" / "v0.png").string() + ": size: expected 10x6 (the w/h of its camera in " +
                     (capture / "sparse" / "0").string() + "), got 8x6");
  SceneLoadOptions no_pixels;
  no_pixels.load_images = false;
  EXPECT_NO_THROW(load_scene(capture, no_pixels)) << "without pixels nothing about them is checked";

  // An unreadable image.
  write_file(capture / "images" / "v3.png", "garbage");
  scene.cameras[0].width = 8;
  write_colmap_model(capture / "sparse" / "0", scene, true);
  EXPECT_NE(input_error_of([&] { load_scene(capture); }).find("v3.png: unreadable image"), std::string::npos);

  // No images/ folder anywhere above a model.
  write_colmap_model(dir / "lonely" / "sparse" / "0", scene, false);
  EXPECT_NE(input_error_of([&] { load_scene(dir / "lonely" / "sparse" / "0", no_pixels); })
                .find("expected an images/ folder beside or above the COLMAP model"),
            std::string::npos);

  SceneLoadOptions bad;
  bad.downscale = 0;
  EXPECT_NE(input_error_of([&] { bad.check(); }).find("downscale: expected an integer >= 1"), std::string::npos);
  bad.downscale = 100;
  EXPECT_NE(input_error_of([&] { load_scene(capture, bad); }).find("downscale 100 leaves no pixel"), std::string::npos);
  bad.downscale = 1;
  bad.background = Eigen::Vector3f(2.0f, 0.0f, 0.0f);
  EXPECT_NE(input_error_of([&] { bad.check(); }).find("background"), std::string::npos);
}

TEST(SceneLoader, FoxIntrinsicsWithoutPixels) {
  ADF_REQUIRE_SHARED(fox, "fox");
  SceneLoadOptions options;
  options.load_images = false;
  // 67 frames, 17 of whose images are absent: an error by default, naming the first and the count.
  const std::string msg = input_error_of([&] { load_scene(fox, options); });
  EXPECT_NE(msg.find("frames[4].file_path: image 'images/0005.jpg' not found"), std::string::npos) << msg;
  EXPECT_NE(msg.find("17 of 67 views"), std::string::npos) << msg;

  options.missing_images = MissingImages::Skip;
  const Scene s = load_scene(fox, options);
  EXPECT_EQ(s.views.size(), 50u);
  EXPECT_EQ(s.skipped_images.size(), 17u);
  ASSERT_EQ(s.cameras.size(), 1u);
  const Camera& c = s.cameras[0];
  EXPECT_EQ(c.model, CameraModel::OpenCV);
  EXPECT_EQ(c.width, 1080);
  EXPECT_EQ(c.height, 1920);
  EXPECT_EQ(c.fx, 1375.52);  // exact: fl_x is given, camera_angle_x is not used
  EXPECT_EQ(c.fy, 1374.49);
  EXPECT_EQ(c.cx, 554.558);
  EXPECT_EQ(c.cy, 965.268);
  EXPECT_EQ(c.k1, 0.0578421);
  EXPECT_EQ(c.k2, -0.0805099);
  EXPECT_EQ(c.p1, -0.000980296);
  EXPECT_EQ(c.p2, 0.00015575);
  EXPECT_EQ(s.aabb_scale, 4.0);
  // The fox capture looks inward: every camera lies at distance <= 1 of the working origin,
  // and the focus point lies in front of every camera.
  const Eigen::Vector3d focus = compute_focus_point(s);
  for (const View& v : s.views) {
    // 1e-9: the farthest camera lands on 1 up to rounding.
    EXPECT_LE((s.work_from_world * camera_center(v.cam_from_world)).norm(), 1.0 + 1e-9);
    EXPECT_GT((v.cam_from_world * focus).z(), 0.0);
  }
}

TEST(SceneLoader, FoxPixelsAtDownscale4) {
  ADF_REQUIRE_SHARED(fox, "fox");
  SceneLoadOptions options;
  options.downscale = 4;
  options.missing_images = MissingImages::Skip;
  const auto start = std::chrono::steady_clock::now();
  const Scene s = load_scene(fox, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(s.images.size(), 50u);
  EXPECT_EQ(s.cameras[0].width, 270);
  EXPECT_EQ(s.cameras[0].height, 480);
  // 1e-12: a division by 4 is exact up to one rounding.
  EXPECT_NEAR(s.cameras[0].fx, 1375.52 / 4, 1e-12);
  for (const Image8& img : s.images) {
    EXPECT_EQ(img.width, 270);
    EXPECT_EQ(img.height, 480);
  }
  RecordProperty("fox_load_seconds", std::to_string(seconds));
}

}  // namespace
}  // namespace adf
