#include "adf/audit/html_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "adf/audit/audit_dataset.h"
#include "adf/audit/png_data_uri.h"
#include "adf/audit/svg_histogram.h"
#include "adf/bake/disparity_io.h"
#include "adf/bake/flow_io.h"
#include "adf/bake/flow_viz.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/image.h"
#include "html_util.h"
#include "report_audit_tables.h"
#include "report_validation.h"
#include "text_table.h"

namespace adf::audit {
namespace {

namespace fs = std::filesystem;

constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:1.5em;color:#222}"
    "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
    "td:first-child,th:first-child{text-align:left}"
    "figure{display:inline-block;margin:4px;vertical-align:top}figcaption{font-size:11px;max-width:320px}"
    "section.pair{border-top:1px solid #ddd;margin-top:1em}";

// Mask values as grey, value / (2 threshold) clamped to [0, 1] (the threshold is mid-grey);
// NaN red.
Image8 mask_image(const std::vector<float>& values, int w, int h, double scale_max) {
  Image8 img(w, h);
  for (std::size_t p = 0; p < values.size(); ++p) {
    std::uint8_t* px = img.rgb.data() + p * 3;
    const float v = values[p];
    if (!std::isfinite(v)) {
      px[0] = 255, px[1] = 0, px[2] = 0;
      continue;
    }
    const double g = std::clamp(static_cast<double>(v) / scale_max, 0.0, 1.0);
    px[0] = px[1] = px[2] = static_cast<std::uint8_t>(std::lround(255.0 * g));
  }
  return img;
}

Image8 right_half(const Image8& wide) {
  const int w = wide.width / 2;
  Image8 out(w, wide.height);
  for (int y = 0; y < wide.height; ++y)
    std::copy_n(wide.pixel(w, y), static_cast<std::size_t>(w) * 3, out.pixel(0, y));
  return out;
}

std::string figure(const Image8& image, int thumb_width, const std::string& caption) {
  const Image8 t = thumbnail(image, thumb_width);
  return "<figure><img src=\"" + png_data_uri(t) + "\" width=\"" + std::to_string(t.width) + "\" height=\"" +
         std::to_string(t.height) + "\" alt=\"" + html_escape(caption) + "\"><figcaption>" + html_escape(caption) +
         "</figcaption></figure>";
}

struct MaskChannel {
  std::string name;
  double threshold;  // 0: none (foreground alpha)
  const std::vector<float>* values;
};

// The histogram range of a mask's metric in the report (MaskSpec::histogram_max).
double histogram_max(const bake::MaskSpec& spec, float threshold) {
  if (spec.histogram_max > 0.0) return spec.histogram_max;
  return std::min(static_cast<double>(spec.max_threshold), 5.0 * static_cast<double>(threshold));
}

// The validation.json to show: the explicit one (a file or its folder; it must exist), else
// DATASET/../validation/validation.json when present.
std::optional<fs::path> validation_json_of(const fs::path& dataset_dir, const fs::path& given) {
  if (!given.empty()) {
    const fs::path file = fs::is_directory(given) ? given / "validation.json" : given;
    if (!fs::exists(file)) throw_input_error(file.string(), "--validation", "no such validation file (adf validate writes it)");
    return file;
  }
  fs::path dataset = dataset_dir.lexically_normal();
  if (dataset.filename().empty()) dataset = dataset.parent_path();  // "run/dataset/"
  const fs::path sibling = dataset.parent_path() / "validation" / "validation.json";
  if (fs::exists(sibling)) return sibling;
  return std::nullopt;
}

}  // namespace

void ReportOptions::check() const {
  if (thumbnail_width < 16 || thumbnail_width > 4096)
    throw_input_error("report options", "thumbnail_width", "expected 16..4096 px");
  if (histogram_bins < 2 || histogram_bins > 1000)
    throw_input_error("report options", "histogram_bins", "expected 2..1000");
}

std::string report_html(const fs::path& dataset_dir, const ReportOptions& options) {
  options.check();
  const Dataset dataset = read_dataset(dataset_dir);
  const bake::MaskThresholds& th = dataset.thresholds;
  std::vector<Histogram> mask_hist;  // by bake::Mask
  for (const bake::MaskSpec& spec : bake::kMasks)
    mask_hist.push_back(make_histogram(0.0, histogram_max(spec, th[spec.mask]), options.histogram_bins));
  std::vector<float> magnitudes;  // of the valid labels, for the flow-magnitude histogram
  std::size_t total_pixels = 0, total_valid = 0;
  std::array<bool, bake::kNumMasks> stored = {};  // a mask newer than the dataset's format is absent

  std::string pairs_html;
  for (const DatasetPair& pair : dataset.pairs) {
    const PairLabels labels = read_pair_labels(pair);
    for (int k = 0; k < bake::kNumMasks; ++k) stored[k] = stored[k] || !labels.metrics[k].empty();
    // A stereo sample's views are frames i (left) and j (right).
    const char* key_i = pair.stereo ? "left" : "frame_i";
    const Image8 frame_i = read_image_rgb8(pair.file(key_i));
    const Image8 frame_j = read_image_rgb8(pair.file(pair.stereo ? "right" : "frame_j"));
    if (frame_i.width != pair.width || frame_i.height != pair.height)
      throw_input_error(pair.file(key_i).string(), "size", "differs from the manifest's width x height");

    bake::FlowField flow = labels.flow;  // unknown values drawn black, not as huge motions
    std::size_t valid = 0;
    for (std::size_t p = 0; p < flow.num_pixels(); ++p) {
      if (!flow.valid[p]) flow.uv[2 * p] = flow.uv[2 * p + 1] = std::nanf("");
      const bool v = flow.valid[p] && labels.stored_valid[p] >= 0.5f;
      if (v) {
        ++valid;
        magnitudes.push_back(std::hypot(flow.uv[2 * p], flow.uv[2 * p + 1]));
      }
      if (labels.foreground[p] < 0.5f) {
        for (int k = 0; k < bake::kNumMasks; ++k)
          if (!labels.metrics[k].empty()) mask_hist[k].add(static_cast<double>(labels.metrics[k][p]));
      }
    }
    total_pixels += flow.num_pixels();
    total_valid += valid;
    bake::FlowField with_validity = flow;
    for (std::size_t p = 0; p < flow.num_pixels(); ++p)
      with_validity.valid[p] = flow.valid[p] && labels.stored_valid[p] >= 0.5f;

    const int tw = options.thumbnail_width;
    pairs_html += "<section class=\"pair\"><h3>" + std::string(pair.stereo ? "stereo sample " : "pair ") +
                  html_escape(pair.id) + "</h3><p>" + std::to_string(pair.width) + " x " + std::to_string(pair.height) +
                  (pair.stereo ? ", baseline " + fmt_number(pair.baseline, 4) : "") + ", valid " +
                  fmt_number(100.0 * static_cast<double>(valid) / static_cast<double>(flow.num_pixels()), 1) +
                  " %</p>\n";
    if (pair.stereo) {
      pairs_html += figure(frame_i, tw, "left view (image_2/" + pair.id + "_10)");
      pairs_html += figure(frame_j, tw, "right view (image_3/" + pair.id + "_10)");
      pairs_html += figure(bake::flow_to_rgb(flow), tw, "left disparity as the flow (-d, 0) to the right view (black: no label)");
      if (pair.files.count("disparity_pfm_right")) {
        bake::FlowField right = bake::disparity_flow(bake::read_disparity_pfm(pair.file("disparity_pfm_right")), 1.0f);
        for (std::size_t p = 0; p < right.num_pixels(); ++p)
          if (!right.is_valid(static_cast<int>(p % right.width), static_cast<int>(p / right.width)))
            right.uv[2 * p] = right.uv[2 * p + 1] = std::nanf("");
        pairs_html += figure(bake::flow_to_rgb(right), tw, "right disparity as the flow (+d, 0) to the left view");
      }
    } else {
      pairs_html += figure(frame_i, tw, "frame i (" + pair.id + "_10)");
      pairs_html += figure(frame_j, tw, "frame j (" + pair.id + "_11)");
      pairs_html += figure(bake::flow_to_rgb(flow), tw, "flow i -> j (colour wheel, black: no label)");
    }
    pairs_html += figure(right_half(bake::flow_validity_side_by_side(with_validity, {}, &frame_i)), tw,
                         "validity overlay (invalid tinted red)");
    std::vector<MaskChannel> channels;
    for (const bake::MaskSpec& spec : bake::kMasks)
      channels.push_back({std::string(spec.channel), static_cast<double>(th[spec.mask]), &labels.metric(spec.mask)});
    channels.push_back({std::string(bake::kMaskChannelNames[bake::kForegroundChannel]), 0.0, &labels.foreground});
    for (const MaskChannel& c : channels) {
      if (c.values->empty()) continue;  // a mask newer than the dataset's format
      const double scale = c.threshold > 0.0 ? 2.0 * c.threshold : 1.0;
      const std::string caption = c.threshold > 0.0
                                      ? c.name + " (black 0, mid-grey = threshold " +
                                            fmt_number(c.threshold, 3) + ", white >= " + fmt_number(scale, 3) + ")"
                                      : c.name + " alpha (black 0, white 1)";
      pairs_html += figure(mask_image(*c.values, pair.width, pair.height, scale), tw, caption);
    }
    pairs_html += "</section>\n";
  }

  float max_mag = 1.0f;
  for (float m : magnitudes) max_mag = std::max(max_mag, m);
  Histogram flow_hist = make_histogram(0.0, std::ceil(static_cast<double>(max_mag)), options.histogram_bins);
  for (float m : magnitudes) flow_hist.add(static_cast<double>(m));

  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>adf dataset report: " +
                     html_escape(dataset_dir.string()) + "</title><style>" + kStyle + "</style></head><body>\n";
  html +=
      "<h1>Dataset report</h1><p><code>" + html_escape(dataset_dir.string()) +
      "</code>: " + std::to_string(dataset.pairs.size()) + (dataset.kind == "stereo" ? " stereo samples" : " pairs") +
      ", valid " +
      fmt_number(total_pixels ? 100.0 * static_cast<double>(total_valid) / static_cast<double>(total_pixels)
                              : std::nan(""),
                 1) +
      " % of pixels; thresholds";
  for (int k = 0; k < bake::kNumMasks; ++k) {
    const bake::MaskSpec& spec = bake::kMasks[k];
    html.append(k == 0 ? " " : ", ").append(spec.key).append(" ").append(fmt_number(th.value[k], 3));
    if (!spec.unit.empty()) html.append(" ").append(spec.unit);
  }
  html += ".</p>\n";

  const fs::path audit_path = dataset_dir / "audit.json";
  if (fs::exists(audit_path)) html += audit_tables_html(audit_path);
  if (const std::optional<fs::path> v = validation_json_of(dataset_dir, options.validation))
    html += validation_panel_html(*v, options.thumbnail_width);

  html += "<h2>Histograms</h2><p>Flow magnitude over the valid labels; mask values over the background pixels "
          "(red line: threshold).</p>\n<div>";
  html += histogram_svg(flow_hist, dataset.kind == "stereo" ? "disparity px (valid labels)" : "flow magnitude px (valid labels)");
  for (int k = 0; k < bake::kNumMasks; ++k) {
    const bake::MaskSpec& spec = bake::kMasks[k];
    if (!stored[k]) continue;
    std::string title(spec.channel);
    if (!spec.unit.empty()) title.append(" ").append(spec.unit);
    html += histogram_svg(mask_hist[k], title, static_cast<double>(th.value[k]));
  }
  html += "</div>\n<h2>Pairs</h2>\n" + pairs_html + "</body></html>\n";
  return html;
}

void write_report(const fs::path& dataset_dir, const fs::path& out_html, const ReportOptions& options) {
  write_text_atomically(out_html, report_html(dataset_dir, options));
}

}  // namespace adf::audit
