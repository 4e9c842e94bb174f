#include "adf/bake/dataset_writer.h"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "adf/bake/flow_io.h"
#include "adf/bake/flow_viz.h"
#include "adf/bake/pair_job.h"
#include "adf/bake/pair_pipeline.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/core/stop_request.h"
#include "adf/field/render_model.h"
#include "adf/field/render_occupancy.h"

namespace adf::bake {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json matrix_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

struct PairFiles {
  std::string frame_i, frame_j, flow_kitti, flow_flo, depth_i, depth_j, tau, viz;
  std::array<std::string, kMaskChannels> masks;  // masks/<id>_<name>.exr, kMaskChannelNames order
};

PairFiles pair_files(const std::string& id) {
  PairFiles f{"image_2/" + id + "_10.png", "image_2/" + id + "_11.png", "flow_occ/" + id + "_10.png",
              "flow/" + id + ".flo",       "depth/" + id + "_10.exr",   "depth/" + id + "_11.exr",
              "tau/" + id + ".exr",        "viz/" + id + ".png",        {}};
  for (int c = 0; c < kMaskChannels; ++c) f.masks[c] = "masks/" + id + "_" + std::string(kMaskChannelNames[c]) + ".exr";
  return f;
}

json files_json(const PairFiles& f) {
  json masks = json::object();
  for (int c = 0; c < kMaskChannels; ++c) masks[std::string(kMaskChannelNames[c])] = f.masks[c];
  return {{"frame_i", f.frame_i},   {"frame_j", f.frame_j}, {"flow_kitti", f.flow_kitti},
          {"flow_flo", f.flow_flo}, {"masks", masks},       {"depth_i", f.depth_i},
          {"depth_j", f.depth_j},   {"tau", f.tau},         {"viz", f.viz}};
}

// Channel c of `image` as a single-channel image named kDatasetExrChannel.
ImageF exr_plane(const ImageF& image, int c) {
  ImageF plane(image.width, image.height, 1);
  plane.channel_names = {kDatasetExrChannel};
  for (std::size_t p = 0; p < plane.data.size(); ++p)
    plane.data[p] = image.data[p * static_cast<std::size_t>(image.channels) + static_cast<std::size_t>(c)];
  return plane;
}

// The entry of a complete pair, or null when it is missing, unreadable, lists a missing file or
// lists other files than this format version's (an older version's pair is baked again).
json complete_entry(const fs::path& out_dir, const std::string& id) {
  const fs::path entry_path = out_dir / "manifest" / (id + ".json");
  if (!fs::exists(entry_path)) return nullptr;
  json entry = json::parse(read_text_file(entry_path), nullptr, false);
  if (entry.is_discarded() || !entry.is_object() || !entry.contains("files") || !entry["files"].is_object())
    return nullptr;
  const PairFiles f = pair_files(id);
  if (entry["files"] != files_json(f)) return nullptr;
  for (const std::string* path :
       {&f.frame_i, &f.frame_j, &f.flow_kitti, &f.flow_flo, &f.depth_i, &f.depth_j, &f.tau, &f.viz})
    if (!fs::exists(out_dir / *path)) return nullptr;
  for (const std::string& path : f.masks)
    if (!fs::exists(out_dir / path)) return nullptr;
  return entry;
}

json statistics(const BakedPair& baked) {
  const size_t n = baked.flow.num_pixels();
  double sums[kMaskChannels] = {};
  size_t counts[kMaskChannels] = {};
  double ssim_valid = 0.0;
  size_t n_valid = 0;
  for (size_t p = 0; p < n; ++p) {
    const float* m = baked.masks.data.data() + p * kMaskChannels;
    for (int c = 0; c < kMaskChannels; ++c)
      if (std::isfinite(m[c])) sums[c] += static_cast<double>(m[c]), ++counts[c];
    if (baked.flow.valid[p]) ssim_valid += static_cast<double>(m[static_cast<int>(Mask::kSsim)]), ++n_valid;
  }
  json stats;
  for (int c = 0; c < kMaskChannels; ++c)
    stats["mean_" + baked.masks.channel_names[c]] = counts[c] > 0 ? sums[c] / static_cast<double>(counts[c]) : 0.0;
  const double valid_fraction = static_cast<double>(n_valid) / static_cast<double>(n);
  stats["valid_fraction"] = valid_fraction;
  // Valid share times the mean SSIM of the kept pixels: high when much is kept and it matches.
  stats["quality"] = n_valid > 0 ? valid_fraction * (1.0 - ssim_valid / static_cast<double>(n_valid)) : 0.0;
  return stats;
}

// The .flo keeps every pixel that has a flow value, before the masks.
FlowField unfiltered(const BakedPair& baked) {
  FlowField f = baked.flow;
  f.valid = baked.has_flow;
  return f;
}

// A pair ready to be written: everything bake_one computed, kept alive until its files are out.
struct PendingPair {
  std::string id;
  BakedPair baked;
  json entry;
};

// Bakes a job and builds its manifest entry; writes nothing.
PendingPair bake_one(const PairRenderer& renderer, PairJob& job, const BakeOptions& options) {
  const Camera& camera = job.camera;
  const PosePair& pair = job.pair;
  PendingPair p;
  p.id = pair_id(job.index);
  p.baked = bake_pair(renderer, job, options.bake);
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
             {"files", files_json(pair_files(p.id))},
             {"statistics", statistics(p.baked)}};
  if (pair.view_j >= 0) p.entry["view_j"] = pair.view_j;
  return p;
}

// Writes a pair's files, in parallel (each atomically), then its manifest entry, which marks the
// pair complete.
void write_pair(const fs::path& out_dir, const PendingPair& p) {
  const PairFiles f = pair_files(p.id);
  const BakedPair& baked = p.baked;
  std::vector<std::function<void()>> writes = {
      [&] { write_png(out_dir / f.frame_i, baked.frame_i); },
      [&] { write_png(out_dir / f.frame_j, baked.frame_j); },
      [&] { write_flow_kitti_png(out_dir / f.flow_kitti, baked.flow); },
      [&] { write_flow_flo(out_dir / f.flow_flo, unfiltered(baked)); },
      [&] { write_exr(out_dir / f.depth_i, exr_plane(baked.depth_i, 0)); },
      [&] { write_exr(out_dir / f.depth_j, exr_plane(baked.depth_j, 0)); },
      [&] { write_exr(out_dir / f.tau, exr_plane(baked.tau, 0)); },
      [&] { write_png(out_dir / f.viz, flow_validity_side_by_side(baked.flow, {}, &baked.frame_i)); },
  };
  for (int c = 0; c < kMaskChannels; ++c)
    writes.push_back([&, c] { write_exr(out_dir / f.masks[c], exr_plane(baked.masks, c)); });
  parallel_for(0, static_cast<std::int64_t>(writes.size()), 1, [&](std::int64_t i) { writes[i](); });
  write_text_atomically(out_dir / "manifest" / (p.id + ".json"), p.entry.dump(2) + "\n");
}

}  // namespace

void BakeOptions::check() const {
  if (pairs_file.empty() && (pairs < 1 || pairs > 1000000))
    throw_input_error("bake options", "pairs", "expected 1..1000000 pairs");
  if (width < 0 || height < 0 || (width > 0) != (height > 0) || width > 16384 || height > 16384)
    throw_input_error("bake options", "width/height", "expected both > 0 (at most 16384) or both unset");
  if (pairs_in_flight < 1 || pairs_in_flight > 64)
    throw_input_error("bake options", "pairs_in_flight", "expected 1..64 pairs");
  poses.check();
  bake.check();
  hybrid.render.check();
  hybrid.occlusion.check();
  field::check_occupancy_refine(occupancy_refine, "bake options");
}

std::string pair_id(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

BakeSummary bake_dataset(field::Model trained, const fs::path& model_dir, const fs::path& out_dir,
                         const BakeOptions& options, const std::function<void(const BakeProgress&)>& progress,
                         const TriangleMesh* mesh_world) {
  options.check();
  // What the renderers read: the trained model prepared for rendering (its refined grid, frozen snapshots).
  const field::RenderModel render(
      std::move(trained), {.occupancy_refine = options.occupancy_refine, .fp32_mlp = options.fp32_mlp});
  const field::Model& model = render.model();
  const PairRenderer renderer =
      make_pair_renderer(render, mesh_world, options.renderer, model_dir.string(), options.hybrid);
  if (model.views.empty() || model.cameras.empty())
    throw_input_error(model_dir.string(), "views", "the model has no training cameras to bake around");
  std::vector<PosePair> file_pairs;
  if (!options.pairs_file.empty()) file_pairs = read_pairs_file(options.pairs_file, model);
  const int total = file_pairs.empty() ? options.pairs : static_cast<int>(file_pairs.size());
  for (const char* sub : {"image_2", "flow_occ", "flow", "masks", "depth", "tau", "viz", "manifest"})
    fs::create_directories(out_dir / sub);

  const auto start = std::chrono::steady_clock::now();
  BakeSummary summary;
  summary.pairs = total;
  summary.renderer = renderer.kind();
  // One slot a pair, sized up front: prepare fills a skipped pair's while finish fills others'.
  json entries = json::array();
  entries.get_ref<json::array_t&>().resize(static_cast<size_t>(total));
  std::vector<fs::path> photos;
  if (options.bake.num_foreground > 0)
    photos = texture_photos(model, options.textures, model_dir.string(), summary.textures_note);
  summary.photo_textures = !photos.empty();
  const char* texture_kind = summary.photo_textures ? "photo" : "render";
  PairJobs jobs(renderer, options.seed, options.bake.num_foreground, std::move(photos));
  const auto report_done = [&](int done) {
    if (progress)
      progress({done, total, summary.skipped,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
  };
  // Pairs bake concurrently (pair_pipeline.h); the poses, textures and the writing of files go
  // in pair order. A pair counts as done once its manifest entry is written.
  const auto prepare = [&](int k) -> std::optional<PairJob> {
    json entry = complete_entry(out_dir, pair_id(k));
    if (!entry.is_null()) {
      entries[static_cast<size_t>(k)] = std::move(entry);
      return std::nullopt;
    }
    PosePair pair;
    int view = 0;
    if (file_pairs.empty()) {
      // Which training view's intrinsics: the first view's camera (all pairs share one K).
      const Camera camera = bake_camera(model.cameras[0], options.width, options.height);
      pair = sample_pose_pair(render, camera, options.seed, static_cast<std::uint64_t>(k), options.poses);
      view = pair.source_view;
    } else {
      pair = file_pairs[k];
      view = std::max(0, pair.source_view);
    }
    return jobs.make(k, bake_camera(model.cameras[model.views[view].camera_index], options.width, options.height),
                     pair);
  };
  const auto bake = [&](PairJob& job) {
    PendingPair p = bake_one(renderer, job, options);
    if (job.texture_view >= 0)
      p.entry["foreground_texture"] = {{"view", job.texture_view}, {"source", texture_kind}};
    return p;
  };
  const auto finish = [&](int k, std::optional<PendingPair> baked) {
    json& entry = entries[static_cast<size_t>(k)];
    if (baked) {
      write_pair(out_dir, *baked);
      entry = std::move(baked->entry);
      ++summary.baked;
    } else {
      ++summary.skipped;
    }
    summary.mean_valid_fraction += entry["statistics"]["valid_fraction"].get<double>() / total;
    report_done(k + 1);
  };
  run_pair_pipeline(total, options.pairs_in_flight, prepare, bake, finish);
  // Stopped early: every pair written so far is complete (its manifest entry is its last file);
  // manifest.json, which says the dataset is complete, is not written.
  throw_if_stop_requested(out_dir.string(), std::to_string(summary.baked + summary.skipped) + " of " +
                                                std::to_string(total) + " pairs complete; the same command resumes");
  json thresholds = json::object();
  json masks = json::array();  // the mask table (mask_table.h), so that readers need no copy of it
  for (const MaskSpec& spec : kMasks) {
    thresholds[std::string(spec.key)] = options.bake.thresholds[spec.mask];
    masks.push_back({{"channel", spec.channel},
                     {"label", spec.label},
                     {"threshold_key", spec.key},
                     {"default_threshold", spec.default_threshold},
                     {"reject", spec.reject == Reject::kAtOrAbove ? "at_or_above" : "at_or_below"},
                     {"unit", spec.unit},
                     {"since_format", spec.since_format}});
  }
  const json manifest = {
      {"format", {{"name", kDatasetFormatName}, {"version", kDatasetFormatVersion}}},
      {"seed", options.seed},
      {"thresholds", thresholds},
      {"masks", masks},
      {"foreground_pieces", options.bake.num_foreground},
      {"foreground_textures",
       options.bake.num_foreground > 0 ? (summary.photo_textures ? "photos" : "renders") : "none"},
      {"renderer", renderer_name(renderer.kind())},
      {"occupancy", {{"refine", options.occupancy_refine}, {"resolution", model.occupancy.resolution()}}},
      {"mlp_precision", render.mlp_precision()},
      {"scene", model.scene_source},
      {"model", model_dir.string()},
      {"pairs_file", options.pairs_file.string()},
      {"num_pairs", total},
      {"pairs", entries}};
  write_text_atomically(out_dir / "manifest.json", manifest.dump(2) + "\n");
  return summary;
}

}  // namespace adf::bake
