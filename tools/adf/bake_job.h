#pragma once
// The bake stage shared by `adf bake` and `adf run`: its CLI options and the run with a
// progress line (pairs done, pairs/s, ETA).
#include <CLI/CLI.hpp>
#include <string>

#include "adf/bake/dataset_writer.h"

namespace adf::cli {

// --renderer field|hybrid|auto and the mask thresholds (each mask's MaskSpec::flag, --th-occ ...),
// shared by adf bake and adf validate (which bakes as adf bake does).
void add_renderer_option(CLI::App& cmd, bake::RendererChoice& renderer);
void add_mask_threshold_options(CLI::App& cmd, bake::MaskThresholds& thresholds);

// --pairs, --seed, --foreground, --width, --height, --pairs-file, --renderer, --th-*.
void add_bake_options(CLI::App& cmd, bake::BakeOptions& options, std::string& pairs_file);

// Reads MODEL/mesh.ply for the hybrid renderer unless options.renderer is Field (auto: when the
// file exists; hybrid: it must exist).
void run_bake_job(const std::string& model_dir, const std::string& out_dir, const bake::BakeOptions& options);

}  // namespace adf::cli
