#pragma once
// The bake stage shared by `adf bake` and `adf run`: a model folder baked into a dataset with a
// progress line (pairs done, pairs/s, ETA) on stderr and a summary on stdout.
#include <string>

#include "adf/bake/dataset_writer.h"

namespace adf::app {

// Reads MODEL/mesh.ply for the hybrid renderer unless options.renderer is Field (auto: when the
// file exists; hybrid: it must exist). One writer a dataset: OUT is locked (core/folder_lock.h).
bake::BakeSummary run_bake_job(const std::string& model_dir, const std::string& out_dir,
                               const bake::BakeOptions& options);

}  // namespace adf::app
