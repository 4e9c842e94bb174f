#pragma once
// Histograms drawn as inline SVG (no scripts, no external resources) for the HTML report.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace adf::audit {

struct Histogram {
  double lo = 0.0, hi = 1.0;        // bins split [lo, hi) evenly; the last bin also takes hi
  std::vector<std::size_t> counts;  // one a bin
  std::size_t below = 0, above = 0, non_finite = 0;
  void add(double value);
};

Histogram make_histogram(double lo, double hi, int bins);  // ADF_CHECK hi > lo, bins >= 1

// Bars scaled to the fullest bin; `marker` draws a vertical line (e.g. a mask threshold).
std::string histogram_svg(const Histogram& histogram, const std::string& title,
                          std::optional<double> marker = std::nullopt);

}  // namespace adf::audit
