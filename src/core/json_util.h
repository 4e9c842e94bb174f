#pragma once
// Private helpers for reading JSON inputs with errors that point into the file.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace adf::detail {

// Parses a JSON file. Malformed JSON is an InputError naming the file, the line and column
// and what the parser expected.
nlohmann::json parse_json_file(const std::filesystem::path& path);

// obj[key] as a double when present (null counts as absent); an InputError naming
// `file` and `field` (e.g. "frames[3].fl_x") when it is not a number.
std::optional<double> json_number(const nlohmann::json& obj, const std::string& key,
                                  const std::string& file, const std::string& field);

}  // namespace adf::detail
