// Hybrid (mesh + field) rendering against field marching, and midpoint depth against exact depth.
//
//   adf_render_bench MODEL CAMERAS [--views N] [--width 640] [--height 480] [--threads 2]
//                    [--scene SCENE] [--depth-views holdout|train|all] [--depth-count N] [--band B]
//                    [--no-front-check] [--tail-transmittance T] [--tail-step-scale K] [--band-step-scale K]
//                    [--segment-samples N] [--first-round N] [--min-round N] [--max-round N]
//                    [--tile-rays N]
//                    [--repeat N] [--occupancy-refine N]   (--help describes them)
//
// MODEL holds model.adf and mesh.ply (adf extract); CAMERAS is a transforms.json-layout file.
// Speed: the first N cameras of CAMERAS (evenly spread), resized to width x height (intrinsics
// scaled), rendered by both paths: rays/s and network samples/s of each (wall and process-CPU
// time; the CPU-time ratio is the one that stays meaningful on a shared machine; --repeat N
// renders each view N times and keeps the fastest, as adf_field_bench keeps the best of its
// repetitions: this VM's speed drifts by up to ~30% over minutes), the speedup,
// the hybrid statistics, the median relative depth difference over pixels where both paths
// reach opacity 0.5 (finite midpoint depth), and the PSNR of the hybrid render against the field one.
// Depth (with --scene, an `adf synth` folder holding depth/NNNN.exr): the model's held-out (or
// training) views at their own resolution, midpoint z-depth of both paths against the exact
// z-depth over pixels of surfaces (finite exact depth; a pixel the model leaves without a
// surface scores an infinite error), and the PSNR of each path against the photo.
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "adf/core/error.h"
#include "adf/core/heap.h"
#include "adf/core/image.h"
#include "adf/core/transforms_json.h"
#include "adf/field/field_renderer.h"
#include "adf/field/render_model.h"
#include "adf/geometry/hybrid_renderer.h"
#include "adf/geometry/mesh_io.h"
#include "adf/geometry/model_mesh.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Args {
  std::string model, cameras, scene;
  int views = 4;
  int width = 640, height = 480;
  int threads = 2;
  std::string depth_views = "holdout";
  int depth_count = 1 << 30;  // at most this many depth views
  float band = -1.0f;  // < 0: the default of HybridRenderOptions
  bool front_check = true;
  float tail_transmittance = -1.0f;  // < 0: the default
  int tail_step_scale = 0;           // 0: the default
  int band_step_scale = 0;           // 0: the default
  int segment_samples = 0;           // 0: the default (FieldRenderOptions, both paths)
  int first_round = 0;               // 0: the default (HybridRenderOptions)
  int min_round = 0;                 // 0: the default (HybridRenderOptions)
  int max_round = 0;                 // 0: the default (HybridRenderOptions)
  int tile_rays = 0;                 // 0: the default (FieldRenderOptions, both paths)
  float transmittance_min = -1.0f;   // < 0: the default (FieldRenderOptions, both paths)
  int repeat = 1;                    // timed renders per view and path; the fastest counts
  int occupancy_refine = 2;          // render occupancy grid refinement, as adf render / bake
  bool fp32_mlp = false;             // as adf render / bake --fp32-mlp
};

// Returns false (with CLI11's exit code in `exit_code`) when the command line asks for help or is bad.
bool parse(int argc, char** argv, Args& a, int& exit_code) {
  CLI::App app{"Hybrid (mesh + field) rendering against field marching; midpoint depth against exact depth"};
  app.add_option("MODEL", a.model, "model folder (model.adf and mesh.ply from adf extract)")->required();
  app.add_option("CAMERAS", a.cameras, "cameras in the transforms.json layout")->required();
  app.add_option("--views", a.views, "cameras timed (evenly spread)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--width", a.width, "render width")->capture_default_str()->check(CLI::Range(1, 16384));
  app.add_option("--height", a.height, "render height")->capture_default_str()->check(CLI::Range(1, 16384));
  app.add_option("--threads", a.threads, "worker threads")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--scene", a.scene, "adf synth folder with depth/NNNN.exr: midpoint depth against exact depth");
  app.add_option("--depth-views", a.depth_views, "which model views the depth section renders")
      ->capture_default_str()
      ->check(CLI::IsMember({"holdout", "train", "all"}));
  app.add_option("--depth-count", a.depth_count, "at most this many depth views")->check(CLI::PositiveNumber);
  app.add_option("--band", a.band, "hybrid band in working units (default: HybridRenderOptions)")
      ->check(CLI::PositiveNumber);
  app.add_flag("!--no-front-check", a.front_check, "hybrid without the occupancy check in front of the band");
  app.add_option("--tail-transmittance", a.tail_transmittance, "hybrid tail switch (default: the renderer's)")
      ->check(CLI::Range(0.0f, 0.1f));
  app.add_option("--tail-step-scale", a.tail_step_scale, "hybrid tail step scale")->check(CLI::Range(1, 64));
  app.add_option("--band-step-scale", a.band_step_scale, "hybrid band step scale")->check(CLI::Range(1, 8));
  app.add_option("--segment-samples", a.segment_samples, "field path: most samples per wavefront round")
      ->check(CLI::Range(1, 1024));
  app.add_option("--first-round", a.first_round, "hybrid: samples of a ray's first round")->check(CLI::Range(1, 64));
  app.add_option("--min-round", a.min_round, "hybrid: fewest samples of a later round")->check(CLI::Range(1, 64));
  app.add_option("--max-round", a.max_round, "hybrid: most samples of a round")->check(CLI::Range(1, 64));
  app.add_option("--tile-rays", a.tile_rays, "rays per wavefront tile (hybrid: ray slots)")->check(CLI::Range(1, 65536));
  app.add_option("--transmittance-min", a.transmittance_min, "early termination of both paths (default: the renderers')")
      ->check(CLI::Range(1e-6f, 0.1f));
  app.add_flag("--fp32-mlp", a.fp32_mlp, "MLPs in fp32 (default: bf16 where supported, as adf render / bake)");
  app.add_option("--occupancy-refine", a.occupancy_refine, "render occupancy grid refinement (1: the trained grid)")
      ->capture_default_str()
      ->check(CLI::IsMember({1, 2, 4}));
  app.add_option("--repeat", a.repeat, "timed renders per view and path; the fastest counts")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e);
    return false;
  }
  return true;
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timer {
  Clock::time_point wall0 = Clock::now();
  double cpu0 = cpu_seconds();
  double wall() const { return std::chrono::duration<double>(Clock::now() - wall0).count(); }
  double cpu() const { return cpu_seconds() - cpu0; }
};

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double share_at_most(const std::vector<double>& v, double limit) {
  if (v.empty()) return 0.0;
  return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double x) { return x <= limit; })) /
         static_cast<double>(v.size());
}

// The camera for an image of w x h covering the same field of view.
adf::Camera resized(const adf::Camera& c, int w, int h) {
  adf::Camera r = c;
  const double sx = static_cast<double>(w) / static_cast<double>(c.width);
  const double sy = static_cast<double>(h) / static_cast<double>(c.height);
  r.width = w, r.height = h;
  r.fx *= sx, r.cx *= sx, r.fy *= sy, r.cy *= sy;
  return r;
}

struct PathRun {
  adf::field::RenderedView view;
  std::vector<int> ray_samples;  // network samples of each ray
  std::int64_t samples = 0;
  double wall = 0.0, cpu = 0.0;
};

// Renders rays `repeat` times with a path (the fastest render's times count), counting the
// network samples of every ray.
template <typename RenderRays>
PathRun run_path(const adf::Camera& camera, const adf::Rigid3d& cam_from_world, const adf::Sim3d& work_from_world,
                 int repeat, const RenderRays& render_rays) {
  PathRun run;
  const adf::RayGenerator gen(camera, cam_from_world, work_from_world);
  run.view.rays.resize(static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height));
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u)
      run.view.rays[static_cast<size_t>(v) * static_cast<size_t>(camera.width) + static_cast<size_t>(u)] =
          gen.pixel_center_ray(u, v);
  std::vector<adf::field::RenderedRay> out;
  run.wall = std::numeric_limits<double>::infinity();
  for (int k = 0; k < repeat; ++k) {
    const Timer t;
    render_rays(run.view.rays, out);
    if (t.wall() < run.wall) run.wall = t.wall(), run.cpu = t.cpu();
  }
  for (const adf::field::RenderedRay& r : out) run.samples += r.n_samples, run.ray_samples.push_back(r.n_samples);
  adf::field::assemble_view(camera.width, camera.height, out, run.view);
  return run;
}

struct Totals {
  std::int64_t rays = 0, samples = 0;
  double wall = 0.0, cpu = 0.0;
  std::vector<int> ray_samples;
  void add(const PathRun& r) {
    ray_samples.insert(ray_samples.end(), r.ray_samples.begin(), r.ray_samples.end());
    rays += static_cast<std::int64_t>(r.view.rays.size());
    samples += r.samples;
    wall += r.wall, cpu += r.cpu;
  }
  void print(const char* name, int threads) const {
    std::printf("  %-7s %8.3f Mrays/s wall, %8.3f Mrays/s per %d cores of CPU time; %7.2f M network samples/s "
                "(wall); %.1f samples/ray\n",
                name, 1e-6 * static_cast<double>(rays) / wall, 1e-6 * static_cast<double>(rays) / (cpu / threads),
                threads, 1e-6 * static_cast<double>(samples) / wall,
                static_cast<double>(samples) / static_cast<double>(rays));
    std::vector<int> sorted = ray_samples;
    std::sort(sorted.begin(), sorted.end());
    const auto at = [&](double q) { return sorted.empty() ? 0 : sorted[static_cast<size_t>(q * (sorted.size() - 1))]; };
    std::printf("          samples per ray: median %d, p75 %d, p90 %d, p99 %d\n", at(0.5), at(0.75), at(0.9), at(0.99));
  }
};

// Relative midpoint-depth differences over pixels where both renders have a surface.
void depth_differences(const adf::ImageF& a, const adf::ImageF& b, std::vector<double>& out) {
  for (size_t i = 0; i < a.data.size(); ++i)
    if (std::isfinite(a.data[i]) && std::isfinite(b.data[i]) && a.data[i] > 0.0f)
      out.push_back(std::abs(static_cast<double>(b.data[i]) - static_cast<double>(a.data[i])) /
                    static_cast<double>(a.data[i]));
}

void print_stats(const adf::HybridStats& s) {
  const double n = static_cast<double>(s.rays);
  std::printf("  hybrid: fast path %.1f%% of rays; fallbacks: miss %.1f%%, band %.1f%%, front %.1f%%\n",
              100.0 * static_cast<double>(s.mesh_rays) / n, 100.0 * static_cast<double>(s.fallback_miss) / n,
              100.0 * static_cast<double>(s.fallback_band) / n, 100.0 * static_cast<double>(s.fallback_front) / n);
}

void accumulate(adf::HybridStats& total, const adf::HybridStats& s) {
  total.rays += s.rays, total.mesh_rays += s.mesh_rays, total.fallback_miss += s.fallback_miss;
  total.fallback_band += s.fallback_band, total.fallback_front += s.fallback_front;
}

int run(const Args& args) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(args.threads));
  adf::field::Model trained = adf::field::load_model(args.model);
  const auto refine_start = std::chrono::steady_clock::now();
  const adf::field::RenderModel model(std::move(trained),
                                      {.occupancy_refine = args.occupancy_refine, .fp32_mlp = args.fp32_mlp});
  const double refine_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - refine_start).count();
  const adf::TriangleMesh mesh = adf::read_render_mesh(args.model);
  adf::HybridRenderOptions options;
  if (args.band > 0.0f) options.band = args.band;
  options.check_front = args.front_check;
  if (args.tail_transmittance >= 0.0f) options.tail_transmittance = args.tail_transmittance;
  if (args.tail_step_scale > 0) options.tail_step_scale = args.tail_step_scale;
  if (args.band_step_scale > 0) options.band_step_scale = args.band_step_scale;
  if (args.segment_samples > 0) options.field.segment_samples = args.segment_samples;
  if (args.first_round > 0) options.first_round_samples = args.first_round;
  if (args.min_round > 0) options.min_round_samples = args.min_round;
  if (args.max_round > 0) options.max_round_samples = args.max_round;
  if (args.tile_rays > 0) options.field.tile_rays = args.tile_rays;
  if (args.transmittance_min > 0.0f) options.field.transmittance_min = args.transmittance_min;
  const adf::HybridRenderer hybrid(model, mesh, options);
  const auto field_rays = [&](const std::vector<adf::Ray>& rays, std::vector<adf::field::RenderedRay>& out) {
    adf::field::render_rays(model, rays, out, options.field);
  };
  std::printf("adf_render_bench: model %s (%lld steps), mesh %zu triangles, band %.4f, front check %s, "
              "occupancy %d^3 (refined in %.2f s), mlp %s, %d threads\n",
              args.model.c_str(), static_cast<long long>(model.model().steps), mesh.num_triangles(),
              static_cast<double>(options.band), options.check_front ? "on" : "off", model.occupancy().resolution(),
              refine_seconds, model.mlp_precision(), args.threads);

  const adf::Scene cams = adf::read_transforms_json(args.cameras, adf::MissingImages::Ignore);
  if (cams.views.empty()) adf::throw_input_error(args.cameras, "frames", "expected at least one camera");
  {
    const int n = std::min<int>(args.views, static_cast<int>(cams.views.size()));
    Totals field_total, hybrid_total;
    adf::HybridStats stats_total;
    std::vector<double> rel_depth;
    double psnr_sum = 0.0, psnr_min = 1e9;
    for (int k = 0; k < n; ++k) {
      const adf::View& view = cams.views[static_cast<size_t>(k) * cams.views.size() / static_cast<size_t>(n)];
      const adf::Camera camera =
          resized(cams.cameras[static_cast<size_t>(view.camera_index)], args.width, args.height);
      const PathRun ref = run_path(camera, view.cam_from_world, model.work_from_world(), args.repeat, field_rays);
      adf::HybridStats stats;
      const PathRun fast = run_path(camera, view.cam_from_world, model.work_from_world(), args.repeat,
                                    [&](const std::vector<adf::Ray>& rays, std::vector<adf::field::RenderedRay>& out) {
                                      hybrid.render_rays(rays, out, &stats);
                                    });
      field_total.add(ref), hybrid_total.add(fast);
      accumulate(stats_total, stats);
      depth_differences(ref.view.depth_z, fast.view.depth_z, rel_depth);
      const double p = adf::field::psnr(fast.view.rgb, ref.view.rgb);
      psnr_sum += p, psnr_min = std::min(psnr_min, p);
    }
    std::printf("speed: %d views at %dx%d\n", n, args.width, args.height);
    field_total.print("field", args.threads);
    hybrid_total.print("hybrid", args.threads);
    std::printf("  speedup %.2fx wall, %.2fx CPU time; network samples %.2fx fewer\n", field_total.wall / hybrid_total.wall,
                field_total.cpu / hybrid_total.cpu,
                static_cast<double>(field_total.samples) / static_cast<double>(hybrid_total.samples));
    print_stats(stats_total);
    std::printf("  hybrid vs field: median relative depth difference %.4f%% over %zu pixels (%.1f%% within 0.5%%); "
                "PSNR of hybrid against field %.2f dB mean, %.2f dB worst view\n",
                100.0 * median(rel_depth), rel_depth.size(), 100.0 * share_at_most(rel_depth, 0.005),
                psnr_sum / n, psnr_min);
  }

  if (args.scene.empty()) return 0;
  const adf::Scene scene = adf::read_transforms_json(fs::path(args.scene) / "transforms.json");
  std::vector<double> err_field, err_hybrid, rel_depth;
  double psnr_field = 0.0, psnr_hybrid = 0.0;
  int n_views = 0;
  adf::HybridStats stats_total;
  for (const adf::field::ModelView& mv : model.model().views) {
    if ((args.depth_views == "holdout" && !mv.holdout) || (args.depth_views == "train" && mv.holdout)) continue;
    if (n_views >= args.depth_count) break;
    const auto it = std::find_if(scene.views.begin(), scene.views.end(), [&](const adf::View& v) { return v.name == mv.name; });
    if (it == scene.views.end()) adf::throw_input_error(args.scene, "frames", "no view named " + mv.name + " (a model of another scene?)");
    const fs::path depth_path = fs::path(args.scene) / "depth" / (fs::path(mv.name).stem().string() + ".exr");
    const adf::ImageF truth = adf::read_image_float(depth_path);
    const adf::Image8 photo = adf::read_image_rgb8(it->image_path);
    const adf::Camera& camera = scene.cameras[static_cast<size_t>(it->camera_index)];
    if (truth.width != camera.width || truth.height != camera.height)
      adf::throw_input_error(depth_path.string(), "size", "expected the camera's width x height");
    const PathRun ref = run_path(camera, it->cam_from_world, model.work_from_world(), 1, field_rays);
    adf::HybridStats stats;
    const PathRun fast = run_path(camera, it->cam_from_world, model.work_from_world(), 1,
                                  [&](const std::vector<adf::Ray>& rays, std::vector<adf::field::RenderedRay>& out) {
                                    hybrid.render_rays(rays, out, &stats);
                                  });
    accumulate(stats_total, stats);
    const int z = std::max(0, truth.channel("Z"));
    for (int v = 0; v < truth.height; ++v)
      for (int u = 0; u < truth.width; ++u) {
        const double exact = static_cast<double>(truth.at(u, v, z));
        if (!std::isfinite(exact) || !(exact > 0.0)) continue;  // background
        const auto rel = [&](const adf::ImageF& d) {
          const double m = static_cast<double>(d.at(u, v));
          return std::isfinite(m) ? std::abs(m - exact) / exact : std::numeric_limits<double>::infinity();
        };
        err_field.push_back(rel(ref.view.depth_z));
        err_hybrid.push_back(rel(fast.view.depth_z));
      }
    depth_differences(ref.view.depth_z, fast.view.depth_z, rel_depth);
    psnr_field += adf::field::psnr(ref.view.rgb, photo);
    psnr_hybrid += adf::field::psnr(fast.view.rgb, photo);
    ++n_views;
  }
  if (n_views == 0) adf::throw_input_error(args.model, "views", "no " + args.depth_views + " views to compare");
  std::printf("depth: %d %s views of %s at their own resolution, %zu surface pixels\n", n_views,
              args.depth_views.c_str(), args.scene.c_str(), err_field.size());
  for (const auto& [name, err] : {std::pair{"field", &err_field}, std::pair{"hybrid", &err_hybrid}})
    std::printf("  %-7s midpoint depth vs exact: median relative error %.4f%%, %.1f%% of pixels within 0.5%%, "
                "%.1f%% within 5%%\n",
                name, 100.0 * median(*err), 100.0 * share_at_most(*err, 0.005), 100.0 * share_at_most(*err, 0.05));
  print_stats(stats_total);
  std::printf("  PSNR against the photos: field %.2f dB, hybrid %.2f dB (difference %.3f dB); hybrid vs field median "
              "relative depth difference %.4f%%\n",
              psnr_field / n_views, psnr_hybrid / n_views, std::abs(psnr_field - psnr_hybrid) / n_views,
              100.0 * median(rel_depth));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  adf::use_huge_page_heap(argv);  // as adf does
  adf::keep_large_buffers_on_the_heap();
  Args args;
  int exit_code = 0;
  if (!parse(argc, argv, args, exit_code)) return exit_code;
  try {
    return run(args);
  } catch (const adf::InputError& e) {
    std::fprintf(stderr, "adf_render_bench: error: %s\n", e.what());
    return 2;
  }
}
