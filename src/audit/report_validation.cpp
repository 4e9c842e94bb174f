#include "report_validation.h"

#include "adf/audit/png_data_uri.h"
#include "adf/core/image.h"
#include "adf/validate/validation_io.h"
#include "html_util.h"
#include "text_table.h"

namespace adf::audit {
namespace {

namespace fs = std::filesystem;

std::string metric_row(const std::string& label, const validate::ValidationMetrics& m) {
  const auto td = [](const std::string& s) { return "<td>" + s + "</td>"; };
  return "<tr>" + td(html_escape(label)) + td(fmt_number(m.warp_error, 2)) + td(fmt_number(m.warp_error_classical, 2)) +
         td(fmt_number(m.warp_error_zero_flow, 2)) + td(fmt_number(m.warp_error_ratio, 3)) +
         td(fmt_number(m.ssim_error, 4)) + td(fmt_number(m.ssim_error_classical, 4)) +
         td(fmt_number(m.label_vs_classical_median_px, 3)) + td(fmt_number(m.motion_median_px, 1)) +
         td(fmt_number(m.psnr, 2)) + td(fmt_number(100.0 * m.valid_fraction, 1)) + "</tr>\n";
}

std::string figure(const fs::path& file, int thumb_width, const std::string& caption) {
  const Image8 t = thumbnail(read_image_rgb8(file), thumb_width);
  return "<figure><img src=\"" + png_data_uri(t) + "\" width=\"" + std::to_string(t.width) + "\" height=\"" +
         std::to_string(t.height) + "\" alt=\"" + html_escape(caption) + "\"><figcaption>" + html_escape(caption) +
         "</figcaption></figure>";
}

}  // namespace

std::string validation_panel_html(const fs::path& validation_json, int thumbnail_width) {
  const validate::ValidationReport r = validate::read_validation(validation_json);
  const fs::path dir = validation_json.parent_path();
  std::string html =
      "<h2 id=\"validation\">Validation on held-out photos</h2><p>From <code>" + html_escape(validation_json.string()) +
      "</code> (<code>adf validate</code>, " + html_escape(r.renderer) +
      " renderer): the labels between two real photos the field never saw, scored by warping photo j onto photo "
      "i. Warp errors are mean |I_i - I_i'| on 0..255 over the evaluated pixels, for the labels, a classical flow "
      "from the photos alone (OpenCV DIS) and zero flow on the same pixels; ratio = labels / classical; "
      "|l-c| = median |label - classical| where the classical flow is forward-backward consistent; PSNR of the "
      "rendered frame i against photo i.</p>\n<table><tr><th>pair (i, j)</th><th>warp</th><th>classical</th>"
      "<th>zero flow</th><th>ratio</th><th>1-SSIM</th><th>1-SSIM classical</th><th>|l-c| px</th>"
      "<th>motion px</th><th>PSNR dB</th><th>valid %</th></tr>\n";
  for (const validate::PairValidation& p : r.pairs) html += metric_row(p.name_i + ", " + p.name_j, p.metrics);
  html += metric_row("overall (pixel-weighted)", r.overall) + "</table>\n";
  for (const validate::PairValidation& p : r.pairs) {
    const validate::PairImageFiles f = validate::pair_image_files(p.index);
    html += "<section class=\"pair\"><h3>held-out pair " + std::to_string(p.index) + ": " + html_escape(p.name_i) +
            " &rarr; " + html_escape(p.name_j) + "</h3>\n";
    html += figure(dir / f.real_i, thumbnail_width, "photo i (undistorted)");
    html += figure(dir / f.render_i, thumbnail_width, "rendered frame i");
    html += figure(dir / f.real_j_warped, thumbnail_width, "photo j warped to i by the labels");
    html += figure(dir / f.error, thumbnail_width, "|photo i - warped photo j| x 4 (dark red: not evaluated)");
    html += figure(dir / f.valid, thumbnail_width, "labels valid (white)");
    html += "</section>\n";
  }
  return html;
}

}  // namespace adf::audit
