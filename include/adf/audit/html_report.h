#pragma once
// `adf report DATASET --out report.html`: one self-contained HTML page (docs/audit.md): per pair
// thumbnails of both frames, the flow colour image, the validity overlay and each mask channel
// (base64 PNG data URIs); histograms of the valid labels' flow magnitude and of each mask's
// values (inline SVG); the audit tables when DATASET/audit.json exists; the validation panel
// (report_validation.h) when a validation is found. No scripts, fonts or other external resources.
#include <filesystem>
#include <string>

namespace adf::audit {

struct ReportOptions {
  int thumbnail_width = 320;  // thumbnails are box-downscaled to about this width
  int histogram_bins = 40;
  // `adf validate`'s validation.json (or its folder) for the validation panel; empty: the
  // dataset's sibling DATASET/../validation/ when it holds one (the layout of adf run).
  std::filesystem::path validation;
  void check() const;         // InputError unless thumbnail_width in 16..4096, bins in 2..1000
};

// InputError on a missing or malformed dataset (audit_dataset.h), an unreadable audit.json, or
// an explicit validation that is missing or malformed.
std::string report_html(const std::filesystem::path& dataset_dir, const ReportOptions& options = {});

// report_html written atomically to out_html.
void write_report(const std::filesystem::path& dataset_dir, const std::filesystem::path& out_html,
                  const ReportOptions& options = {});

}  // namespace adf::audit
