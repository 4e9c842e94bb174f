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

#include "adf/bake/pair_job.h"
#include "adf/bake/pair_pipeline.h"
#include "adf/bake/stereo_pairs.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/parallel.h"
#include "adf/core/stop_request.h"
#include "adf/field/render_model.h"
#include "adf/field/render_occupancy.h"
#include "sample_layout.h"

namespace adf::bake {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Every path (string) of a "files" object, nested objects included.
void collect_paths(const json& files, std::vector<std::string>& paths) {
  for (const auto& [key, value] : files.items()) {
    if (value.is_string()) paths.push_back(value.get<std::string>());
    else if (value.is_object()) collect_paths(value, paths);
  }
}

// The entry of a complete sample, or null when it is missing, unreadable, lists a missing file or
// lists other files than this format version's layout (an older version's pair is baked again).
json complete_entry(const fs::path& out_dir, const std::string& id, const SampleLayout& layout) {
  const fs::path entry_path = out_dir / "manifest" / (id + ".json");
  if (!fs::exists(entry_path)) return nullptr;
  json entry = json::parse(read_text_file(entry_path), nullptr, false);
  if (entry.is_discarded() || !entry.is_object() || !entry.contains("files") || !entry["files"].is_object())
    return nullptr;
  const json files = layout.files(id);
  if (entry["files"] != files) return nullptr;
  std::vector<std::string> paths;
  collect_paths(files, paths);
  for (const std::string& path : paths)
    if (!fs::exists(out_dir / path)) return nullptr;
  return entry;
}

// Writes a sample's files, in parallel (each atomically), then its manifest entry, which marks the
// sample complete.
void write_sample(const fs::path& out_dir, const PendingSample& p) {
  parallel_for(0, static_cast<std::int64_t>(p.writes.size()), 1, [&](std::int64_t i) { p.writes[i](out_dir); });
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
  stereo.check();
  if (stereo.enabled && !pairs_file.empty())
    throw_input_error("bake options", "pairs_file", "--pairs-file gives flow pairs; --stereo samples its own");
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
  const bool stereo = options.stereo.enabled;
  const SampleLayout layout = stereo ? stereo_layout() : flow_layout();
  for (const std::string& sub : layout.folders) fs::create_directories(out_dir / sub);
  // Stereo samples have no foreground pieces (stereo_sample.h).
  const int num_foreground = stereo ? 0 : options.bake.num_foreground;
  const BaselineRange baseline = stereo ? parse_baseline_range(options.stereo.baseline, "--baseline") : BaselineRange{};

  const auto start = std::chrono::steady_clock::now();
  BakeSummary summary;
  summary.pairs = total;
  summary.renderer = renderer.kind();
  // One slot a pair, sized up front: prepare fills a skipped pair's while finish fills others'.
  json entries = json::array();
  entries.get_ref<json::array_t&>().resize(static_cast<size_t>(total));
  std::vector<fs::path> photos;
  if (num_foreground > 0)
    photos = texture_photos(model, options.textures, model_dir.string(), summary.textures_note);
  summary.photo_textures = !photos.empty();
  const char* texture_kind = summary.photo_textures ? "photo" : "render";
  PairJobs jobs(renderer, options.seed, num_foreground, std::move(photos));
  const auto report_done = [&](int done) {
    if (progress)
      progress({done, total, summary.skipped,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
  };
  // Pairs bake concurrently (pair_pipeline.h); the poses, textures and the writing of files go
  // in pair order. A pair counts as done once its manifest entry is written.
  const auto prepare = [&](int k) -> std::optional<PairJob> {
    json entry = complete_entry(out_dir, pair_id(k), layout);
    if (!entry.is_null()) {
      entries[static_cast<size_t>(k)] = std::move(entry);
      return std::nullopt;
    }
    PosePair pair;
    int view = 0;
    double stereo_baseline = 0.0;
    if (stereo) {
      const Camera camera = bake_camera(model.cameras[0], options.width, options.height);
      const StereoPair sample =
          sample_stereo_pair(render, camera, options.seed, static_cast<std::uint64_t>(k), baseline, options.poses);
      pair = sample.pair;
      stereo_baseline = sample.baseline;
      view = pair.source_view;
    } else if (file_pairs.empty()) {
      // Which training view's intrinsics: the first view's camera (all pairs share one K).
      const Camera camera = bake_camera(model.cameras[0], options.width, options.height);
      pair = sample_pose_pair(render, camera, options.seed, static_cast<std::uint64_t>(k), options.poses);
      view = pair.source_view;
    } else {
      pair = file_pairs[k];
      view = std::max(0, pair.source_view);
    }
    PairJob job =
        jobs.make(k, bake_camera(model.cameras[model.views[view].camera_index], options.width, options.height), pair);
    job.baseline = stereo_baseline;
    return job;
  };
  const auto bake = [&](PairJob& job) {
    PendingSample p = layout.bake(renderer, job, options);
    if (job.texture_view >= 0)
      p.entry["foreground_texture"] = {{"view", job.texture_view}, {"source", texture_kind}};
    return p;
  };
  const auto finish = [&](int k, std::optional<PendingSample> baked) {
    json& entry = entries[static_cast<size_t>(k)];
    if (baked) {
      write_sample(out_dir, *baked);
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
  json manifest = {
      {"format", {{"name", kDatasetFormatName}, {"version", kDatasetFormatVersion}}},
      {"kind", layout.kind},
      {"seed", options.seed},
      {"thresholds", thresholds},
      {"masks", masks},
      {"foreground_pieces", num_foreground},
      {"foreground_textures", num_foreground > 0 ? (summary.photo_textures ? "photos" : "renders") : "none"},
      {"renderer", renderer_name(renderer.kind())},
      {"occupancy", {{"refine", options.occupancy_refine}, {"resolution", model.occupancy.resolution()}}},
      {"mlp_precision", render.mlp_precision()},
      {"scene", model.scene_source},
      {"model", model_dir.string()},
      {"pairs_file", options.pairs_file.string()},
      {"num_pairs", total},
      {"pairs", entries}};
  if (stereo)
    manifest["baseline"] = {{"range", options.stereo.baseline},
                            {"min", baseline.min},
                            {"max", baseline.max},
                            {"unit", baseline.radius_fraction ? "camera_radius" : "input"},
                            {"camera_radius", camera_radius(render)}};
  write_text_atomically(out_dir / "manifest.json", manifest.dump(2) + "\n");
  return summary;
}

}  // namespace adf::bake
