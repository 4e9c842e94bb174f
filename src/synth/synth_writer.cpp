#include "adf/synth/synth_writer.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/image.h"
#include "adf/core/scene.h"
#include "adf/core/transforms_json.h"
#include "adf/geometry/embree_scene.h"
#include "adf/geometry/mesh_io.h"
#include "adf/synth/renderer.h"
#include "adf/synth/synth_scene.h"

namespace adf {

std::string synth_view_stem(int view_index) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%04d", view_index);
  return buffer;
}

SynthSummary write_synth_scene(const std::filesystem::path& out_dir, const SynthOptions& options,
                               const SynthProgress& progress) {
  options.check();
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  for (const char* sub : {"images", "depth"}) {
    std::filesystem::create_directories(out_dir / sub, ec);
    if (ec) throw_input_error(out_dir.string(), "", "cannot create the output folder '" + std::string(sub) + "': " + ec.message());
  }

  const SynthScene scene = build_synth_scene(options);
  const EmbreeScene embree(scene.mesh);
  const RenderOptions render{options.samples, options.seed, options.shadows};

  Scene dataset;
  dataset.source = out_dir / "transforms.json";
  dataset.cameras = {scene.camera};
  const int views = static_cast<int>(scene.cam_from_world.size());
  for (int i = 0; i < views; ++i) {
    const std::string stem = synth_view_stem(i);
    const RenderedView view = render_view(scene, embree, i, render);
    write_png(out_dir / "images" / (stem + ".png"), view.image);
    write_exr(out_dir / "depth" / (stem + ".exr"), view.depth_z);
    View v;
    v.name = "images/" + stem + ".png";
    v.image_path = out_dir / "images" / (stem + ".png");
    v.camera_index = 0;
    v.cam_from_world = scene.cam_from_world[static_cast<std::size_t>(i)];
    dataset.views.push_back(v);
    if (progress) progress(i + 1, views);
  }
  write_mesh(out_dir / "mesh.ply", scene.mesh);
  write_transforms_json(out_dir / "transforms.json", dataset);

  nlohmann::json info;
  info["generator"] = "adf synth";
  info["seed"] = options.seed;
  info["views"] = options.views;
  info["width"] = options.width;
  info["height"] = options.height;
  info["samples"] = options.samples;
  info["fov_x_deg"] = options.fov_x_deg;
  info["shadows"] = options.shadows;
  info["layout"] = options.layout;
  info["texture"] = options.texture;
  info["objects"] = scene.objects.size();
  info["triangles"] = scene.mesh.num_triangles();
  info["world_frame"] = "metres, +z up, floor at z = 0";
  info["depth"] = "depth/NNNN.exr: channel Z, camera-frame z (not ray length) through each pixel centre";
  write_text_atomically(out_dir / "synth.json", info.dump(2) + "\n");

  SynthSummary summary;
  summary.views = views;
  summary.width = scene.camera.width;
  summary.height = scene.camera.height;
  summary.objects = static_cast<int>(scene.objects.size());
  summary.triangles = scene.mesh.num_triangles();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace adf
