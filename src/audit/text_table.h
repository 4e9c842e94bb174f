#pragma once
// A table of strings rendered as fixed-width text or as Markdown (audit output only).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace adf::audit {

struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::size_t> rules_before;  // row indices preceded by a separator (text only)

  std::string text() const {
    std::vector<std::size_t> width(header.size(), 0);
    auto widen = [&](const std::vector<std::string>& row) {
      for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) width[c] = std::max(width[c], row[c].size());
    };
    widen(header);
    for (const auto& r : rows) widen(r);
    auto line = [&](const std::vector<std::string>& row) {
      std::string out;
      for (std::size_t c = 0; c < width.size(); ++c) {
        const std::string cell = c < row.size() ? row[c] : "";
        const std::size_t pad = width[c] - cell.size();
        if (c == 0) {  // first column left-aligned, the others right-aligned
          out.append(cell).append(pad, ' ');
        } else {
          out.append(2 + pad, ' ').append(cell);
        }
      }
      return out + "\n";
    };
    std::size_t total = 0;
    for (std::size_t w : width) total += w + 2;
    std::string out = line(header) + std::string(total > 2 ? total - 2 : 0, '-') + "\n";
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (std::size_t b : rules_before)
        if (b == r) out += std::string(total > 2 ? total - 2 : 0, '-') + "\n";
      out += line(rows[r]);
    }
    return out;
  }

  std::string markdown() const {
    auto line = [](const std::vector<std::string>& row) {
      std::string out = "|";
      for (const auto& cell : row) out.append(" ").append(cell).append(" |");
      return out + "\n";
    };
    std::string out = line(header) + "|";
    for (std::size_t c = 0; c < header.size(); ++c) out += c == 0 ? "---|" : "---:|";
    out += "\n";
    for (const auto& r : rows) out += line(r);
    return out;
  }
};

// "-" for NaN (an empty denominator).
inline std::string fmt_number(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

}  // namespace adf::audit
