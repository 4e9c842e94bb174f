// adf info SCENE: what a scene holds (views, resolution, intrinsics, distortion, bounds).
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "adf/core/normalization.h"
#include "adf/core/scene.h"
#include "command.h"

namespace adf::cli {
namespace {

struct InfoArgs {
  std::string scene;
  bool json = false;
  int downscale = 1;
};

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string vec_str(const Eigen::Vector3d& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", v.x(), v.y(), v.z());
  return buf;
}

nlohmann::json camera_json(const Camera& c) {
  nlohmann::json j = {{"model", std::string(camera_model_name(c.model))},
                      {"width", c.width}, {"height", c.height},
                      {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}};
  if (c.is_fisheye()) {
    j["k1"] = c.k1, j["k2"] = c.k2, j["k3"] = c.k3, j["k4"] = c.k4;
  } else {
    j["k1"] = c.k1, j["k2"] = c.k2, j["k3"] = c.k3, j["p1"] = c.p1, j["p2"] = c.p2;
  }
  return j;
}

void print_text(const Scene& scene, const SceneBoundsSummary& b) {
  std::map<int, int> views_per_camera;
  for (const View& v : scene.views) views_per_camera[v.camera_index]++;
  std::printf("scene          %s (%s)\n", scene.source.string().c_str(),
              std::string(scene_format_name(scene.format)).c_str());
  std::printf("views          %zu", scene.views.size());
  if (!scene.skipped_images.empty())
    std::printf(" with images; %zu more listed without their image file", scene.skipped_images.size());
  std::printf("\n");
  if (!scene.skipped_images.empty()) {
    std::printf("missing images");
    for (size_t i = 0; i < scene.skipped_images.size() && i < 8; ++i) std::printf(" %s", scene.skipped_images[i].c_str());
    if (scene.skipped_images.size() > 8) std::printf(" ... (%zu in all)", scene.skipped_images.size());
    std::printf("\n               (train/run stop on these unless given --skip-missing-images)\n");
  }
  std::printf("cameras        %zu\n", scene.cameras.size());
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    const Camera& c = scene.cameras[i];
    std::printf("camera %-7zu %s %dx%d, %d views\n", i, std::string(camera_model_name(c.model)).c_str(),
                c.width, c.height, views_per_camera[static_cast<int>(i)]);
    std::printf("  intrinsics   fx %.6g  fy %.6g  cx %.6g  cy %.6g (pixel-centre convention)\n", c.fx,
                c.fy, c.cx, c.cy);
    if (!c.has_distortion())
      std::printf("  distortion   none\n");
    else if (c.is_fisheye())
      std::printf("  distortion   fisheye k1 %.6g  k2 %.6g  k3 %.6g  k4 %.6g\n", c.k1, c.k2, c.k3, c.k4);
    else
      std::printf("  distortion   k1 %.6g  k2 %.6g  k3 %.6g  p1 %.6g  p2 %.6g\n", c.k1, c.k2, c.k3, c.p1,
                  c.p2);
  }
  std::printf("camera centres %s .. %s\n", vec_str(b.camera_min).c_str(), vec_str(b.camera_max).c_str());
  std::printf("focus point    %s, farthest camera %.4g units away\n", vec_str(b.focus_point).c_str(),
              b.camera_radius);
  if (b.has_points)
    std::printf("sparse points  %zu, 1%%..99%%: %s .. %s\n", scene.points.size(),
                vec_str(b.points_min).c_str(), vec_str(b.points_max).c_str());
  if (scene.aabb_scale != 1.0) std::printf("aabb_scale     %g\n", scene.aabb_scale);
  const Sim3d& n = scene.work_from_world;
  std::printf("normalisation  x_work = %.6g * R * x_world + %s\n", n.scale, vec_str(n.translation).c_str());
}

void run_info(const InfoArgs& args) {
  SceneLoadOptions options;
  options.load_images = false;
  options.downscale = args.downscale;
  // info reports views without their image instead of failing on them: finding such problems
  // is what it is for. Commands that use the images fail unless --skip-missing-images is given.
  options.missing_images = MissingImages::Skip;
  const Scene scene = load_scene(args.scene, options);
  const SceneBoundsSummary bounds = summarize_bounds(scene);
  if (!args.json) {
    print_text(scene, bounds);
    return;
  }
  nlohmann::json j;
  j["scene"] = scene.source.string();
  j["format"] = std::string(scene_format_name(scene.format));
  j["views"] = scene.views.size();
  j["skipped_images"] = scene.skipped_images;
  j["cameras"] = nlohmann::json::array();
  for (const Camera& c : scene.cameras) j["cameras"].push_back(camera_json(c));
  j["bounds"] = {{"camera_min", vec_json(bounds.camera_min)}, {"camera_max", vec_json(bounds.camera_max)},
                 {"focus_point", vec_json(bounds.focus_point)}, {"camera_radius", bounds.camera_radius}};
  if (bounds.has_points) {
    j["bounds"]["points_min"] = vec_json(bounds.points_min);
    j["bounds"]["points_max"] = vec_json(bounds.points_max);
    j["points"] = scene.points.size();
  }
  j["aabb_scale"] = scene.aabb_scale;
  j["work_from_world"] = {{"scale", scene.work_from_world.scale},
                          {"translation", vec_json(scene.work_from_world.translation)}};
  std::cout << j.dump(2) << "\n";
}

void setup(CLI::App& parent) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = parent.add_subcommand("info", "Print a scene's views, resolution, intrinsics, distortion and bounds");
  cmd->add_option("SCENE", args->scene,
                  "transforms.json (or its folder), a transforms*.json file, or a COLMAP model")
      ->required();
  cmd->add_option("--downscale", args->downscale, "Report intrinsics at this integer downscale")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "Print JSON instead of text");

  cmd->callback([args] { run_info(*args); });
}

ADF_COMMAND(10, setup);

}  // namespace
}  // namespace adf::cli
