#include "report_audit_tables.h"

#include <nlohmann/json.hpp>
#include <vector>

#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "html_util.h"
#include "text_table.h"

namespace adf::audit {
namespace {

using nlohmann::json;

std::string cell(const json& j, const char* key, int decimals, double scale = 1.0) {
  if (!j.contains(key) || !j[key].is_number()) return "-";
  if (j[key].is_number_integer() && decimals == 0) return std::to_string(j[key].get<long long>());
  return fmt_number(scale * j[key].get<double>(), decimals);
}

std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string out = "<table><tr>";
  for (const auto& h : header) out += "<th>" + html_escape(h) + "</th>";
  out += "</tr>";
  for (const auto& r : rows) {
    out += "<tr>";
    for (const auto& c : r) out += "<td>" + html_escape(c) + "</td>";
    out += "</tr>";
  }
  return out + "</table>\n";
}

std::vector<std::string> metric_row(const std::string& name, const json& m) {
  return {name,
          cell(m, "valid_pixels", 0),
          cell(m, "epe_px", 4),
          cell(m, "above_1px_percent", 2),
          cell(m, "above_3px_percent", 2),
          cell(m, "bad_percent", 2),
          cell(m, "coverage_percent", 2)};
}

}  // namespace

std::string audit_tables_html(const std::filesystem::path& path) {
  const json a = json::parse(read_text_file(path), nullptr, false);
  if (a.is_discarded() || !a.is_object() || a.value("kind", "") != "audit" || !a.contains("overall") ||
      !a["overall"].is_object() || !a.contains("pairs") || !a["pairs"].is_array())
    throw_input_error(path.string(), "kind", "expected the JSON written by adf audit");
  const std::vector<std::string> header = {"", "valid px", "EPE px", ">1px %", ">3px %", "bad %", "coverage %"};
  const json& overall = a["overall"];

  std::vector<std::vector<std::string>> pair_rows;
  for (const json& p : a["pairs"]) pair_rows.push_back(metric_row(p.value("id", "?"), p));
  pair_rows.push_back(metric_row("all (pixel-weighted)", overall));
  std::vector<std::string> pair_header = header;
  pair_header[0] = "pair";

  std::vector<std::vector<std::string>> mask_rows;
  if (overall.contains("masks") && overall["masks"].is_array())
    for (const json& m : overall["masks"])
      mask_rows.push_back({m.value("name", "?"), cell(m, "threshold", 3), cell(m, "rejected", 0),
                           cell(m, "rejected_bad", 0), cell(m, "precision", 2, 100.0), cell(m, "recall", 2, 100.0)});

  std::vector<std::vector<std::string>> ablation_rows;
  std::vector<std::string> ablation_header = header;
  ablation_header[0] = "masks";
  if (overall.contains("ablation") && overall["ablation"].is_array())
    for (const json& r : overall["ablation"]) ablation_rows.push_back(metric_row(r.value("name", "?"), r));

  std::string out = "<h2>Label audit</h2><p>Against the truth mesh <code>" +
                    html_escape(a.value("truth_mesh", "")) +
                    "</code> (docs/audit.md). Bad label: error &gt; 3 px or not truly visible in frame j.</p>\n";
  out += "<h3>Stored validity</h3>\n" + html_table(pair_header, pair_rows);
  out += "<h3>Mask precision / recall at catching bad labels</h3>\n" +
         html_table({"mask", "threshold", "rejected px", "rejected bad px", "precision %", "recall %"}, mask_rows);
  out += "<h3>Ablation on label error</h3>\n" + html_table(ablation_header, ablation_rows);
  return out;
}

}  // namespace adf::audit
