// Text, Markdown and JSON renderings of a DatasetAudit.
#include <nlohmann/json.hpp>

#include "adf/audit/dataset_audit.h"
#include "text_table.h"

namespace adf::audit {
namespace {

using nlohmann::json;

json number_or_null(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

bool is_stereo(const DatasetAudit& a) { return a.kind == "stereo"; }

// A stereo audit adds D1-all after ">3px %".
std::vector<std::string> metric_cells(const LabelCounts& c, bool stereo) {
  const LabelMetrics m = label_metrics(c);
  std::vector<std::string> cells = {std::to_string(m.valid_pixels), fmt_number(m.epe_px, 4),
                                    fmt_number(m.above_1px_percent, 2), fmt_number(m.above_3px_percent, 2)};
  if (stereo) cells.push_back(fmt_number(m.outlier_percent, 2));
  cells.push_back(fmt_number(m.bad_percent, 2));
  cells.push_back(fmt_number(m.coverage_percent, 2));
  return cells;
}

std::vector<std::string> metric_header(bool stereo) {
  std::vector<std::string> h = {"valid px", "EPE px", ">1px %", ">3px %"};
  if (stereo) h.push_back("D1-all %");
  h.push_back("bad %");
  h.push_back("coverage %");
  return h;
}

TextTable pairs_table(const DatasetAudit& a) {
  TextTable t;
  t.header = {is_stereo(a) ? "sample" : "pair"};
  const std::vector<std::string> header = metric_header(is_stereo(a));
  t.header.insert(t.header.end(), header.begin(), header.end());
  t.header.push_back("fg px");
  t.header.push_back("mismatch px");
  auto row = [&](const std::string& name, const PairAudit& p) {
    std::vector<std::string> r = {name};
    const auto cells = metric_cells(p.dataset, is_stereo(a));
    r.insert(r.end(), cells.begin(), cells.end());
    r.push_back(std::to_string(p.foreground.pixels));
    r.push_back(std::to_string(p.stored_valid_mismatches));
    return r;
  };
  for (const PairAuditResult& p : a.pairs) t.rows.push_back(row(p.id, p.audit));
  t.rules_before.push_back(t.rows.size());
  t.rows.push_back(row("all (pixel-weighted)", a.overall));
  return t;
}

TextTable masks_table(const PairAudit& p, const bake::MaskThresholds& th) {
  TextTable t;
  t.header = {"mask", "threshold", "rejected px", "rejected bad px", "precision %", "recall %"};
  for (int d = 0; d < kNumDetectors; ++d) {
    const DetectionCounts& c = p.detection[d];
    t.rows.push_back({detectors()[d].name, fmt_number(detectors()[d].threshold(th), 3),
                      std::to_string(c.caught), std::to_string(c.caught_bad), fmt_number(100.0 * c.precision(), 2),
                      fmt_number(100.0 * c.recall(), 2)});
  }
  return t;
}

TextTable ablation_table(const PairAudit& p, bool stereo) {
  TextTable t;
  t.header = {"masks"};
  const std::vector<std::string> header = metric_header(stereo);
  t.header.insert(t.header.end(), header.begin(), header.end());
  for (int r = 0; r < kNumAblationRows; ++r) {
    std::vector<std::string> row = {ablation_rows()[r].name};
    const auto cells = metric_cells(p.ablation[r], stereo);
    row.insert(row.end(), cells.begin(), cells.end());
    t.rows.push_back(row);
  }
  t.rules_before = {1, 6, 7};
  return t;
}

std::string candidates_line(const PairAudit& p) {
  const DetectionCounts& c = p.detection[kNumDetectors - 1];
  return std::to_string(c.bad) + " bad labels (error > 3 px or not truly visible in frame j) among " +
         std::to_string(c.candidates) + " background labels landing in frame j";
}

std::string foreground_line(const PairAudit& p) {
  return std::to_string(p.foreground.pixels) + " px under foreground pieces (exact homography flow, kept out of "
         "every figure above): " + std::to_string(p.foreground.labelled) + " labelled, " +
         std::to_string(p.foreground.valid) + " valid";
}

std::string truth_line(const DatasetAudit& a) {
  return "truth: " + a.truth_mesh.string() + " (" + std::to_string(a.mesh_triangles) + " triangles); " +
         std::to_string(a.overall.labels_without_surface) + " background labels where the truth has no surface; " +
         std::to_string(a.overall.stored_valid_mismatches) +
         " px where the stored validity differs from the recomputed all-masks decision";
}

json metrics_json(const LabelCounts& c, bool stereo) {
  const LabelMetrics m = label_metrics(c);
  json j = {{"valid_pixels", m.valid_pixels},
          {"scored_pixels", c.scored},
          {"epe_px", number_or_null(m.epe_px)},
          {"above_1px_percent", number_or_null(m.above_1px_percent)},
          {"above_3px_percent", number_or_null(m.above_3px_percent)},
          {"bad_percent", number_or_null(m.bad_percent)},
          {"coverage_percent", number_or_null(m.coverage_percent)},
          {"visible_both_pixels", c.visible_both}};
  if (stereo) j["d1_all_percent"] = number_or_null(m.outlier_percent);
  return j;
}

json pair_json(const PairAudit& p, const bake::MaskThresholds& th, bool stereo) {
  json j = metrics_json(p.dataset, stereo);
  j["pixels"] = p.pixels;
  j["foreground"] = {{"pixels", p.foreground.pixels}, {"labelled", p.foreground.labelled}, {"valid", p.foreground.valid}};
  j["labels_without_surface"] = p.labels_without_surface;
  j["stored_valid_mismatches"] = p.stored_valid_mismatches;
  j["masks"] = json::array();
  for (int d = 0; d < kNumDetectors; ++d) {
    const DetectionCounts& c = p.detection[d];
    j["masks"].push_back({{"name", detectors()[d].name},
                          {"threshold", number_or_null(detectors()[d].threshold(th))},
                          {"candidates", c.candidates},
                          {"bad", c.bad},
                          {"rejected", c.caught},
                          {"rejected_bad", c.caught_bad},
                          {"precision", number_or_null(c.precision())},
                          {"recall", number_or_null(c.recall())}});
  }
  j["ablation"] = json::array();
  for (int r = 0; r < kNumAblationRows; ++r) {
    json row = metrics_json(p.ablation[r], stereo);
    row["name"] = ablation_rows()[r].name;
    json masks = json::array();
    for (int d = 0; d < 4; ++d)
      if (ablation_rows()[r].masks & detectors()[d].masks) masks.push_back(detectors()[d].name);
    row["masks"] = masks;
    j["ablation"].push_back(std::move(row));
  }
  return j;
}

}  // namespace

// A stereo dataset's reading of the tables.
std::string stereo_line(const DatasetAudit& a) {
  return is_stereo(a) ? "stereo dataset: the labels are the left view's disparities d as the flow (-d, 0) to the right "
                        "view (frame j); EPE is the disparity EPE, D1-all the share with error > 3 px and > 5 % of the "
                        "true disparity\n"
                      : "";
}

std::string format_audit_table(const DatasetAudit& a) {
  std::string out = stereo_line(a) + "Label error of the stored validity (background pixels):\n" + pairs_table(a).text();
  out += "\nMask precision / recall at catching bad labels (all pairs):\n" + masks_table(a.overall, a.thresholds).text();
  out += candidates_line(a.overall) + "\n";
  out += "\nAblation on label error (masks recomputed from the stored values and thresholds):\n" +
         ablation_table(a.overall, is_stereo(a)).text();
  // Appended piece by piece: GCC 12 reports a false -Wrestrict for "\n" + std::string&& here.
  out += '\n';
  out += foreground_line(a.overall);
  out += '\n';
  out += truth_line(a);
  out += '\n';
  return out;
}

std::string audit_markdown(const DatasetAudit& a) {
  std::string out = "# Label audit of `" + a.dataset.string() + "`\n\n";
  out += "Truth mesh `" + a.truth_mesh.string() + "` (" + std::to_string(a.mesh_triangles) +
         " triangles). Definitions: docs/audit.md. Bad label: error > 3 px or not truly visible in frame j.\n\n";
  if (is_stereo(a)) out += stereo_line(a) + "\n";
  out += "## Label error of the stored validity\n\n" + pairs_table(a).markdown();
  out += "\n## Mask precision / recall at catching bad labels\n\n" + masks_table(a.overall, a.thresholds).markdown();
  out += "\n" + candidates_line(a.overall) + ".\n";
  out += "\n## Ablation on label error\n\nMasks recomputed from the stored values and the manifest's thresholds.\n\n" +
         ablation_table(a.overall, is_stereo(a)).markdown();
  out += "\n## Foreground and consistency\n\n- " + foreground_line(a.overall) + ".\n- " + truth_line(a) + ".\n";
  return out;
}

std::string audit_json(const DatasetAudit& a) {
  json j;
  j["kind"] = "audit";
  j["dataset"] = a.dataset.string();
  j["truth_mesh"] = a.truth_mesh.string();
  j["mesh_triangles"] = a.mesh_triangles;
  j["thresholds"] = json::object();
  for (const bake::MaskSpec& spec : bake::kMasks) j["thresholds"][std::string(spec.key)] = a.thresholds[spec.mask];
  j["bad_label_error_px"] = kBadLabelErrorPx;
  if (is_stereo(a)) j["dataset_kind"] = "stereo";
  j["overall"] = pair_json(a.overall, a.thresholds, is_stereo(a));
  j["pairs"] = json::array();
  for (const PairAuditResult& p : a.pairs) {
    json pj = pair_json(p.audit, a.thresholds, is_stereo(a));
    pj["id"] = p.id;
    pj["width"] = p.width;
    pj["height"] = p.height;
    j["pairs"].push_back(std::move(pj));
  }
  return j.dump(2) + "\n";
}

}  // namespace adf::audit
