#pragma once
// The bake stage shared by `adf bake` and `adf run`: its CLI options and the run with a
// progress line (pairs done, pairs/s, ETA).
#include <CLI/CLI.hpp>
#include <string>

#include "adf/bake/dataset_writer.h"
#include "option_schema.h"

namespace adf::cli {

// The bake's options, one definition for adf bake, adf run and adf batch (which forwards them
// to each scene's adf run): --pairs, --seed, --foreground, --width, --height, --renderer,
// --occupancy-refine, --fp32-mlp, --textures, --pairs-in-flight and each mask's threshold
// (--th-occ, ...). --pairs-file is not among them (it names one scene's poses).
OptionSchema<bake::BakeOptions> bake_option_schema();

// --pairs-file (adf bake, adf run).
void add_pairs_file_option(CLI::App& cmd, std::string& pairs_file);
// bake_option_schema's options and --pairs-file (adf bake).
void add_bake_options(CLI::App& cmd, bake::BakeOptions& options, std::string& pairs_file);

// Reads MODEL/mesh.ply for the hybrid renderer unless options.renderer is Field (auto: when the
// file exists; hybrid: it must exist).
bake::BakeSummary run_bake_job(const std::string& model_dir, const std::string& out_dir,
                               const bake::BakeOptions& options);

}  // namespace adf::cli
