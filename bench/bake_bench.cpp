// Bake throughput (not a test): pairs/s of bake_pair at a given size with all masks and the
// default foreground, for the field and the hybrid renderer, with the time split per stage.
//   build/bench/adf_bake_bench --model MODEL [--pairs 3] [--width 640 --height 480] [--threads 2]
//       [--renderer field|hybrid|both]   (--help lists them)
// The hybrid renderer reads MODEL/mesh.ply (adf extract). Pose pairs and foreground are drawn as
// adf bake draws them (seed 0), so both renderers bake the same pairs, through adf bake's pipeline
// (pair_pipeline.h, --pairs-in-flight) and texture cache (pair_job.h: a short run renders a
// texture for most pairs; a long one amortises them). Writing the files is not timed here (time
// `adf bake` for the whole job). The heap is set up as adf sets it (core/heap.h).
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "adf/bake/bake_pair.h"
#include "adf/bake/pair_job.h"
#include "adf/bake/pair_pipeline.h"
#include "adf/bake/pair_renderer.h"
#include "adf/bake/pose_pairs.h"
#include "adf/bake/texture_source.h"
#include "adf/core/error.h"
#include "adf/core/heap.h"
#include "adf/core/stopwatch.h"
#include "adf/field/model.h"
#include "adf/field/render_model.h"
#include "adf/geometry/mesh_io.h"
#include "adf/geometry/model_mesh.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Args {
  std::string model;
  int pairs = 3, width = 640, height = 480, threads = 2;
  int pairs_in_flight = 3;   // as adf bake
  std::string renderer = "both";
  int occupancy_refine = 2;  // as adf bake
  bool fp32_mlp = false;     // as adf bake --fp32-mlp
  adf::bake::TextureChoice textures = adf::bake::TextureChoice::Auto;  // as adf bake --textures
};

void run(const adf::bake::PairRenderer& renderer, const Args& a) {
  using namespace adf;
  const field::RenderModel& render = renderer.model();
  const field::Model& model = render.model();
  const Camera camera = bake::bake_camera(model.cameras[0], a.width, a.height);
  const bake::BakePairOptions options;
  std::string why;
  std::vector<std::filesystem::path> photos = bake::texture_photos(model, a.textures, a.model, why);
  bake::PairJobs jobs(renderer, 0, options.num_foreground, std::move(photos));
  bake::BakeStageTimes times;
  double valid = 0.0;
  const auto start = Clock::now();
  // As adf bake: the same pipeline, the same texture cache; only the files are not written.
  struct Baked {
    double valid_fraction;
    bake::BakeStageTimes times;
  };
  bake::run_pair_pipeline(
      a.pairs, a.pairs_in_flight,
      [&](int k) -> std::optional<bake::PairJob> {
        return jobs.make(k, camera, bake::sample_pose_pair(render, camera, 0, static_cast<std::uint64_t>(k)));
      },
      [&](bake::PairJob& job) {
        Baked b{0.0, {}};
        const bake::BakedPair baked = bake::bake_pair(renderer, job, options, &b.times);
        size_t n_valid = 0;
        for (std::uint8_t v : baked.flow.valid) n_valid += v;
        b.valid_fraction = static_cast<double>(n_valid) / static_cast<double>(baked.flow.num_pixels());
        return b;
      },
      [&](int, std::optional<Baked> b) {
        valid += b->valid_fraction / a.pairs;
        times += b->times;
      });
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const double per = 1.0 / a.pairs;
  std::printf(
      "%-7s %dx%d %d pairs (mlp %s, %d in flight): %.3f pairs/s (%.2f s/pair), mean valid fraction %.3f\n",
      bake::renderer_name(renderer.kind()), a.width, a.height, a.pairs, render.mlp_precision(),
      a.pairs_in_flight, a.pairs / seconds, seconds * per, valid);
  std::printf("        foreground textures: %d views %s, %.2f s in all%s%s\n", jobs.texture_views(),
              jobs.uses_photos() ? "read from the photos" : "rendered", jobs.texture_seconds(),
              why.empty() ? "" : " (photos not used: ", why.empty() ? "" : (why + ")").c_str());
  std::printf("        per pair, each stage's wall time (overlapping other pairs' stages when more than one is in "
              "flight): render i+j %.2f s, reprojection %.3f s, AO_occ %.2f s, masks %.3f s, foreground+outputs "
              "%.3f s\n",
              times.render * per, times.reprojection * per, times.occlusion * per, times.masks * per,
              times.foreground * per);
}

}  // namespace

int main(int argc, char** argv) {
  adf::use_huge_page_heap(argv);  // as adf does
  adf::keep_large_buffers_on_the_heap();
  Args a;
  CLI::App app{"Bake throughput: pairs/s of bake_pair with all masks, per renderer, with the time per stage"};
  app.add_option("--model", a.model, "model folder (model.adf; mesh.ply for the hybrid renderer)")->required();
  app.add_option("--pairs", a.pairs, "pairs to bake per renderer")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--width", a.width, "frame width")->capture_default_str()->check(CLI::Range(1, 16384));
  app.add_option("--height", a.height, "frame height")->capture_default_str()->check(CLI::Range(1, 16384));
  app.add_option("--threads", a.threads, "worker threads")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--renderer", a.renderer, "which renderers to time")
      ->capture_default_str()
      ->check(CLI::IsMember({"field", "hybrid", "both"}));
  app.add_option("--pairs-in-flight", a.pairs_in_flight, "pairs baked at once (as adf bake --pairs-in-flight)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--textures", a.textures, "foreground textures: auto | photos | renders, as adf bake --textures")
      ->transform(CLI::CheckedTransformer(adf::bake::texture_choices(), CLI::ignore_case));
  app.add_flag("--fp32-mlp", a.fp32_mlp, "MLPs in fp32 (default: bf16 where supported, as adf bake)");
  app.add_option("--occupancy-refine", a.occupancy_refine, "render occupancy grid refinement (1: the trained grid)")
      ->capture_default_str()
      ->check(CLI::IsMember({1, 2, 4}));
  CLI11_PARSE(app, argc, argv);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(a.threads));
  try {
    // What adf bake does before its first pair, timed step by step (wall clock).
    adf::Stopwatch clock;
    adf::field::Model trained = adf::field::load_model(a.model);
    const double load_s = clock.lap();
    const adf::field::RenderModel model(std::move(trained),
                                        {.occupancy_refine = a.occupancy_refine, .fp32_mlp = a.fp32_mlp});
    const double grid_s = clock.lap();
    std::printf("start-up: model %.2f s, render grid and snapshots %.2f s\n", load_s, grid_s);
    if (a.renderer == "field" || a.renderer == "both") run(adf::bake::PairRenderer(model), a);
    if (a.renderer == "hybrid" || a.renderer == "both") {
      clock.lap();
      const adf::TriangleMesh mesh = adf::read_render_mesh(a.model);
      const double mesh_s = clock.lap();
      const adf::bake::PairRenderer renderer(model, mesh);
      std::printf("start-up (hybrid): meshes %.2f s, BVH and occupancy filter %.2f s\n", mesh_s, clock.lap());
      run(renderer, a);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "adf_bake_bench: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
