#pragma once
// Extracting a model's mesh (MODEL/mesh.ply or `out`) and saving its occupancy grid beside it:
// the job of `adf extract`, and the second stage of `adf run`.
#include <filesystem>

#include "adf/geometry/model_mesh.h"

namespace adf::app {

// `out` empty: MODEL/mesh.ply. With mesh.background, MODEL/background_mesh.ply too (the hybrid
// renderer's skip for rays that miss the foreground; model_mesh.h). mesh.source is set to the model folder for error messages.
void run_extract_job(const std::filesystem::path& model_dir, const std::filesystem::path& out,
                     ModelMeshOptions mesh);

}  // namespace adf::app
