#pragma once
// `adf validate MODEL`: the labels of the model's held-out photo pairs checked against the real
// photos (validate/validation.h), written to DIR/validation.json and images; also the last stage
// of `adf run` (DIR/validation/), with a progress line on stderr and the table on stdout.
#include <filesystem>
#include <string>

#include "adf/validate/validation.h"

namespace adf::app {

// Reads MODEL/mesh.ply for the hybrid renderer unless options.renderer is Field (as adf bake).
// Prints the per-pair and overall table on stdout; returns the report written to out_dir.
validate::ValidationReport run_validate_job(const std::filesystem::path& model_dir,
                                            const std::filesystem::path& out_dir,
                                            const validate::ValidationOptions& options);

// The per-pair and overall table printed by adf validate.
std::string format_validation_table(const validate::ValidationReport& report);

}  // namespace adf::app
