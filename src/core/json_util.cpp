#include "json_util.h"

#include <algorithm>
#include <string_view>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"

namespace adf::detail {
namespace {

// 1-based line and column of the character at 0-based offset `pos` in `text`.
std::string line_column(const std::string& text, std::size_t pos) {
  pos = std::min(pos, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// nlohmann's messages read "[json.exception.parse_error.101] parse error at line 2, column 8:
// syntax error ..."; keep the part after the location (we compute the location ourselves).
// `at` is the offset of the character where parsing stopped.
std::string parser_reason(const std::string& what, const std::string& text, std::size_t at) {
  const std::size_t column = what.find("column ");
  const std::size_t colon = what.find(": ", column == std::string::npos ? 0 : column);
  std::string reason = colon == std::string::npos ? what : what.substr(colon + 2);
  const std::string_view rest = std::string_view(text).substr(std::min(at, text.size()));
  for (const char* literal : {"NaN", "nan", "Infinity", "inf"}) {
    if (rest.starts_with(literal)) {
      reason += " (NaN and Infinity are not JSON numbers: expected a finite number)";
      break;
    }
  }
  return reason;
}

}  // namespace

nlohmann::json parse_json_file(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the 1-based offset of the last character read, where parsing failed.
    const std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    throw_input_error(path.string(), line_column(text, offset), "malformed JSON: " + parser_reason(e.what(), text, offset));
  } catch (const nlohmann::json::out_of_range& e) {
    // Number overflow ("number overflow parsing '1e999'"): locate the literal in the text.
    const std::string what = e.what();
    const std::size_t q0 = what.find('\'');
    const std::size_t q1 = q0 == std::string::npos ? q0 : what.find('\'', q0 + 1);
    std::string where = "number";
    if (q1 != std::string::npos) {
      const std::size_t at = text.find(what.substr(q0 + 1, q1 - q0 - 1));
      if (at != std::string::npos) where = line_column(text, at);
    }
    throw_input_error(path.string(), where,
                      "malformed JSON: " + what.substr(what.find(']') + 2) + " (expected a finite number)");
  }
}

std::optional<double> json_number(const nlohmann::json& obj, const std::string& key,
                                  const std::string& file, const std::string& field) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  if (!it->is_number())
    throw_input_error(file, field, std::string("expected a number, got ") + it->type_name() + " " + it->dump());
  return it->get<double>();
}

}  // namespace adf::detail
