// The flow dataset's files of one pair (docs/format.md): frames i and j, KITTI and .flo flow,
// masks, depths, tau, viz.
#include <cmath>
#include <memory>

#include "adf/bake/flow_io.h"
#include "adf/bake/flow_viz.h"
#include "sample_layout.h"

namespace adf::bake {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json flow_files_json(const std::string& id) {
  return {{"frame_i", "image_2/" + id + "_10.png"}, {"frame_j", "image_2/" + id + "_11.png"},
          {"flow_kitti", "flow_occ/" + id + "_10.png"}, {"flow_flo", "flow/" + id + ".flo"},
          {"masks", mask_files_json(id)},               {"depth_i", "depth/" + id + "_10.exr"},
          {"depth_j", "depth/" + id + "_11.exr"},       {"tau", "tau/" + id + ".exr"},
          {"viz", "viz/" + id + ".png"}};
}

// The .flo keeps every pixel that has a flow value, before the masks.
FlowField unfiltered(const BakedPair& baked) {
  FlowField f = baked.flow;
  f.valid = baked.has_flow;
  return f;
}

PendingSample bake_flow_pair(const PairRenderer& renderer, PairJob& job, const BakeOptions& options) {
  const Camera& camera = job.camera;
  const PosePair& pair = job.pair;
  PendingSample p;
  p.id = pair_id(job.index);
  auto baked = std::make_shared<const BakedPair>(bake_pair(renderer, job, options.bake));
  const json files = flow_files_json(p.id);
  p.entry = {{"id", p.id},
             {"width", camera.width},
             {"height", camera.height},
             {"K_i", matrix_json(camera.K())},
             {"K_j", matrix_json(camera.K())},
             {"cam_from_world_i", matrix_json(pair.cam_from_world_i.matrix())},
             {"cam_from_world_j", matrix_json(pair.cam_from_world_j.matrix())},
             {"source_view", pair.source_view},
             {"overlap_estimate", pair.overlap},
             {"renderer", renderer_name(renderer.kind())},
             {"files", files},
             {"statistics", mask_statistics(*baked)}};
  if (pair.view_j >= 0) p.entry["view_j"] = pair.view_j;
  const auto path = [files](const char* key) { return files[key].get<std::string>(); };
  p.writes = {
      [=](const fs::path& out) { write_png(out / path("frame_i"), baked->frame_i); },
      [=](const fs::path& out) { write_png(out / path("frame_j"), baked->frame_j); },
      [=](const fs::path& out) { write_flow_kitti_png(out / path("flow_kitti"), baked->flow); },
      [=](const fs::path& out) { write_flow_flo(out / path("flow_flo"), unfiltered(*baked)); },
      [=](const fs::path& out) { write_exr(out / path("depth_i"), exr_plane(baked->depth_i, 0)); },
      [=](const fs::path& out) { write_exr(out / path("depth_j"), exr_plane(baked->depth_j, 0)); },
      [=](const fs::path& out) { write_exr(out / path("tau"), exr_plane(baked->tau, 0)); },
      [=](const fs::path& out) {
        write_png(out / path("viz"), flow_validity_side_by_side(baked->flow, {}, &baked->frame_i));
      },
  };
  add_mask_writes(p, baked);
  return p;
}

}  // namespace

SampleLayout flow_layout() {
  return {"flow",
          {"image_2", "flow_occ", "flow", "masks", "depth", "tau", "viz", "manifest"},
          flow_files_json,
          bake_flow_pair};
}

}  // namespace adf::bake
