#pragma once
// `adf audit DATASET --truth SCENE`: the label error of a baked dataset against the scene's exact
// geometry, per pair and overall (docs/audit.md). Overall figures are pixel-weighted (every pixel
// of every pair counts once).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "adf/audit/label_audit.h"
#include "adf/audit/true_labels.h"

namespace adf::audit {

struct AuditOptions {
  TruthOptions truth;
  void check() const;
};

struct PairAuditResult {
  std::string id;
  int width = 0, height = 0;
  PairAudit audit;
};

struct DatasetAudit {
  std::filesystem::path dataset, truth_mesh;
  // "stereo": the labels are the left view's disparities (flow (-d, 0) to the right view, frame
  // j), the tables add D1-all (LabelMetrics::outlier_percent); "flow" otherwise.
  std::string kind = "flow";
  bake::MaskThresholds thresholds;
  std::size_t mesh_triangles = 0;
  std::vector<PairAuditResult> pairs;  // manifest order
  PairAudit overall;                   // pixel-weighted
};

// Called after each pair with (pairs done, pairs total).
using AuditProgress = std::function<void(int done, int total)>;

// InputError on a missing or malformed dataset (audit_dataset.h) or truth mesh.
DatasetAudit audit_dataset(const std::filesystem::path& dataset_dir, const std::filesystem::path& truth_scene,
                           const AuditOptions& options = {}, const AuditProgress& progress = {});

// Fixed-width text: per-pair rows, overall, mask precision / recall, ablation, foreground.
std::string format_audit_table(const DatasetAudit& audit);
// The same content as JSON ({"kind": "audit", ...}; NaN figures are null) and as Markdown.
std::string audit_json(const DatasetAudit& audit);
std::string audit_markdown(const DatasetAudit& audit);

}  // namespace adf::audit
