#pragma once
// The validation panel of the report: `adf validate`'s figures (validation.json) as a table, and
// per held-out pair the photo, the render, the warped photo, the error map and the validity.
#include <filesystem>
#include <string>

namespace adf::audit {

// InputError naming the file when it is not a validation JSON or an image it lists is missing.
std::string validation_panel_html(const std::filesystem::path& validation_json, int thumbnail_width);

}  // namespace adf::audit
