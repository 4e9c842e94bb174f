#pragma once
// `adf synth OUT`: renders the synthetic scene and writes it as a dataset folder:
//   OUT/transforms.json   cameras and poses (read back by load_scene)
//   OUT/images/NNNN.png   8-bit RGB renders
//   OUT/depth/NNNN.exr    float32 z-depth (channel "Z") through every pixel centre
//   OUT/mesh.ply          the scene mesh, world frame, vertex colours = albedo
//   OUT/synth.json        the options used, so the scene can be regenerated
// Every file is written atomically.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "adf/synth/synth_options.h"

namespace adf {

struct SynthSummary {
  int views = 0;
  int width = 0, height = 0;
  int objects = 0;
  std::size_t triangles = 0;
  double seconds = 0.0;  // wall time of building and rendering
};

// Called after each rendered view with (views done, views total).
using SynthProgress = std::function<void(int done, int total)>;

SynthSummary write_synth_scene(const std::filesystem::path& out_dir, const SynthOptions& options,
                               const SynthProgress& progress = {});

// "0007" for view 7 (four digits, more when needed).
std::string synth_view_stem(int view_index);

}  // namespace adf
