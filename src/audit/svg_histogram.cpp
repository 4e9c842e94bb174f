#include "adf/audit/svg_histogram.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "adf/core/error.h"
#include "html_util.h"

namespace adf::audit {

void Histogram::add(double value) {
  if (!std::isfinite(value)) {
    ++non_finite;
    return;
  }
  if (value < lo) {
    ++below;
    return;
  }
  if (value > hi) {
    ++above;
    return;
  }
  const int bins = static_cast<int>(counts.size());
  const int b = std::min(bins - 1, static_cast<int>((value - lo) / (hi - lo) * bins));
  ++counts[b];
}

Histogram make_histogram(double lo, double hi, int bins) {
  ADF_CHECK(hi > lo && bins >= 1, "histogram needs hi > lo and at least one bin");
  Histogram h;
  h.lo = lo;
  h.hi = hi;
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  return h;
}

std::string histogram_svg(const Histogram& h, const std::string& title, std::optional<double> marker) {
  constexpr double kW = 320.0, kLeft = 4.0, kTop = 18.0, kPlotH = 80.0;
  const double plot_w = kW - 2 * kLeft;
  const std::size_t peak = std::max<std::size_t>(1, *std::max_element(h.counts.begin(), h.counts.end()));
  const double bar_w = plot_w / static_cast<double>(h.counts.size());
  char buf[256];
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"320\" height=\"120\" viewBox=\"0 0 320 120\">";
  out += "<rect width=\"320\" height=\"120\" fill=\"#fafafa\" stroke=\"#ccc\"/>";
  out += "<text x=\"4\" y=\"13\" font-size=\"11\" font-family=\"sans-serif\">" + html_escape(title) + "</text>";
  for (std::size_t b = 0; b < h.counts.size(); ++b) {
    const double bh = kPlotH * static_cast<double>(h.counts[b]) / static_cast<double>(peak);
    std::snprintf(buf, sizeof buf, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#4a78b5\"/>",
                  kLeft + bar_w * static_cast<double>(b), kTop + kPlotH - bh, std::max(0.5, bar_w - 0.5), bh);
    out += buf;
  }
  if (marker && *marker >= h.lo && *marker <= h.hi) {
    const double x = kLeft + plot_w * (*marker - h.lo) / (h.hi - h.lo);
    std::snprintf(buf, sizeof buf, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#d33\"/>", x, kTop,
                  x, kTop + kPlotH);
    out += buf;
  }
  std::snprintf(buf, sizeof buf,
                "<text x=\"4\" y=\"112\" font-size=\"10\" font-family=\"sans-serif\">%.3g</text>"
                "<text x=\"316\" y=\"112\" font-size=\"10\" font-family=\"sans-serif\" text-anchor=\"end\">%.3g%s</text>",
                h.lo, h.hi, h.above > 0 ? "+" : "");
  out += buf;
  return out + "</svg>";
}

}  // namespace adf::audit
