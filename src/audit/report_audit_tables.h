#pragma once
// The audit tables of DATASET/audit.json (written by `adf audit`) as HTML for the report.
#include <filesystem>
#include <string>

namespace adf::audit {

// InputError naming the file when it is not an audit JSON.
std::string audit_tables_html(const std::filesystem::path& audit_json_path);

}  // namespace adf::audit
