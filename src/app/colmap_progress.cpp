#include "adf/app/colmap_progress.h"

#include <charconv>
#include <string>

namespace adf::app {
namespace {

// Parses a non-negative integer at text[at...]; advances `at` past it.
std::optional<long> number_at(std::string_view text, std::size_t& at) {
  long value = 0;
  const auto [end, ec] = std::from_chars(text.data() + at, text.data() + text.size(), value);
  if (ec != std::errc() || value < 0) return std::nullopt;
  at = static_cast<std::size_t>(end - text.data());
  return value;
}

bool expect(std::string_view text, std::size_t& at, std::string_view literal) {
  if (text.substr(at, literal.size()) != literal) return false;
  at += literal.size();
  return true;
}

// "[k/n]" or "[a/A, b/B]" after `marker`, at its last occurrence that parses.
std::optional<ColmapProgress> last_bracket(std::string_view text, std::string_view marker) {
  for (std::size_t pos = text.rfind(marker); pos != std::string_view::npos;
       pos = pos == 0 ? std::string_view::npos : text.rfind(marker, pos - 1)) {
    std::size_t at = pos + marker.size();
    const auto k = number_at(text, at);
    if (!k || !expect(text, at, "/")) continue;
    const auto n = number_at(text, at);
    if (!n || *n == 0) continue;
    if (expect(text, at, "]")) return ColmapProgress{*k, *n};
    if (!expect(text, at, ", ")) continue;
    const auto b = number_at(text, at);
    if (!b || !expect(text, at, "/")) continue;
    const auto nb = number_at(text, at);
    if (!nb || *nb == 0 || !expect(text, at, "]") || *k < 1) continue;
    return ColmapProgress{(*k - 1) * *nb + *b, *n * *nb};
  }
  return std::nullopt;
}

}  // namespace

std::optional<ColmapProgress> parse_colmap_progress(std::string_view log_text, long n_photos) {
  for (std::string_view marker : {"Processed file [", "Matching image [", "Matching block ["})
    if (auto p = last_bracket(log_text, marker)) return p;
  constexpr std::string_view kRegistering = "Registering image #";
  for (std::size_t pos = log_text.rfind(kRegistering); pos != std::string_view::npos;
       pos = pos == 0 ? std::string_view::npos : log_text.rfind(kRegistering, pos - 1)) {
    std::size_t at = pos + kRegistering.size();
    if (!number_at(log_text, at) || !expect(log_text, at, " (")) continue;
    const auto k = number_at(log_text, at);
    if (k && expect(log_text, at, ")")) return ColmapProgress{*k, n_photos};
  }
  return std::nullopt;
}

double eta_seconds(const ColmapProgress& p, double elapsed_seconds) {
  if (p.done <= 0 || p.total <= 0 || p.done > p.total) return -1.0;
  return elapsed_seconds * static_cast<double>(p.total - p.done) / static_cast<double>(p.done);
}

}  // namespace adf::app
