#include "adf/audit/dataset_audit.h"

#include "adf/audit/audit_dataset.h"
#include "adf/core/error.h"
#include "adf/geometry/mesh_io.h"

namespace adf::audit {

void AuditOptions::check() const { truth.check(); }

DatasetAudit audit_dataset(const std::filesystem::path& dataset_dir, const std::filesystem::path& truth_scene,
                           const AuditOptions& options, const AuditProgress& progress) {
  options.check();
  const Dataset dataset = read_dataset(dataset_dir);
  DatasetAudit audit;
  audit.dataset = dataset_dir;
  audit.truth_mesh = resolve_truth_mesh(truth_scene);
  audit.thresholds = dataset.thresholds;
  audit.kind = dataset.kind;
  const TriangleMesh mesh = read_mesh(audit.truth_mesh);
  if (mesh.empty()) throw_input_error(audit.truth_mesh.string(), "faces", "the truth mesh has no triangles");
  audit.mesh_triangles = mesh.num_triangles();
  const EmbreeScene scene(mesh);

  const int total = static_cast<int>(dataset.pairs.size());
  for (int k = 0; k < total; ++k) {
    const DatasetPair& pair = dataset.pairs[k];
    const PairLabels labels = read_pair_labels(pair);
    const TrueLabels truth = compute_true_labels(scene, pair.camera_i, pair.camera_j, pair.cam_from_world_i,
                                                 pair.cam_from_world_j, options.truth);
    PairAuditResult r;
    r.id = pair.id;
    r.width = pair.width;
    r.height = pair.height;
    r.audit = audit_pair(labels, truth, dataset.thresholds);
    audit.overall.add(r.audit);
    audit.pairs.push_back(std::move(r));
    if (progress) progress(k + 1, total);
  }
  return audit;
}

}  // namespace adf::audit
