// Throughput of the radiance-field kernels on the default Instant-NGP config:
//   training: forward + backward + gradient reduction + Adam, per batch of 2^18 samples;
//   inference: forward_inference and forward_density.
// Samples lie along random rays (step sqrt(3)/1024, as instant-ngp's finest step) so the grid
// lookups have realistic locality. Prints the best of several timed repetitions.
//
//   adf_field_bench [--threads 2] [--seconds 3] [--batch 262144] [--chunk 4096] [--half] [--fp32-training]
// Training runs its MLP layers in bf16 (RadianceField::freeze_training_network after every Adam
// step, as the trainer does) where the CPU has AVX512-BF16, unless --fp32-training.
// --half freezes the fp16 inference grid (RadianceField::freeze_inference_grid, as renders and
// bakes do) before the inference measurements; without it they measure the fp32 grid.
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "adf/core/parallel.h"
#include "adf/field/adam.h"
#include "adf/field/radiance_field.h"
#include "adf/field/workspace.h"

namespace {

using Clock = std::chrono::steady_clock;
using adf::field::Gradients;
using adf::field::GradientBuffer;
using adf::field::RadianceField;
using adf::field::Workspace;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU seconds used by the whole process: robust to other jobs sharing the cores, where wall time
// is not. Throughput "per core-pair" below is samples / (cpu_seconds / threads).
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Samples {
  std::vector<Eigen::Vector3f> positions, dirs;
};

Samples ray_samples(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  const float dt = std::sqrt(3.0f) / 1024.0f;
  Samples s;
  s.positions.reserve(n);
  s.dirs.reserve(n);
  while (s.positions.size() < n) {
    Eigen::Vector3f p(u01(rng), u01(rng), u01(rng));
    const Eigen::Vector3f d = Eigen::Vector3f(gauss(rng), gauss(rng), gauss(rng)).normalized();
    // March until the ray leaves the unit cube (at most 256 samples a ray).
    for (int k = 0; k < 256 && s.positions.size() < n; ++k, p += dt * d) {
      if ((p.array() < 0.0f).any() || (p.array() > 1.0f).any()) break;
      s.positions.push_back(p);
      s.dirs.push_back(d);
    }
  }
  return s;
}

struct Args {
  int threads = 2;
  double seconds = 3.0;
  std::size_t batch = std::size_t{1} << 18;
  std::size_t chunk = 4096;
  bool half = false;
  bool fp32_training = false;
};

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{"Field kernels: training step and inference throughput of the default model on random-ray samples"};
  app.add_option("--threads", args.threads, "worker threads")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--seconds", args.seconds, "seconds per measurement")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--batch", args.batch, "samples per training step")->capture_default_str()->check(CLI::Range(256, 1 << 24));
  app.add_option("--chunk", args.chunk, "samples per parallel task")->capture_default_str()->check(CLI::Range(256, 1 << 24));
  app.add_flag("--half", args.half, "inference on the fp16 snapshot of the grid (as renders and bakes)");
  app.add_flag("--fp32-training", args.fp32_training, "training MLP layers in fp32 (default: bf16 where supported, as adf train)");
  CLI11_PARSE(app, argc, argv);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(args.threads));
  const adf::field::FieldConfig config;
  RadianceField field(config);
  const Samples samples = ray_samples(args.batch, 1);
  const std::size_t n = samples.positions.size();

  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> dL_dsigma(n);
  std::vector<Eigen::Vector3f> dL_drgb(n);
  for (std::size_t i = 0; i < n; ++i) {
    dL_dsigma[i] = 1e-3f * u(rng);
    dL_drgb[i] = Eigen::Vector3f(u(rng), u(rng), u(rng)) * 1e-3f;
  }
  std::vector<float> sigma(n);
  std::vector<Eigen::Vector3f> rgb(n);

  // Deterministic protocol: K fixed chunks, chunk i -> buffer i, each processed in sub-batches.
  const int k_chunks = args.threads;
  std::vector<GradientBuffer> buffers(static_cast<std::size_t>(k_chunks));
  std::vector<Workspace> workspaces(static_cast<std::size_t>(k_chunks));
  for (GradientBuffer& b : buffers) b.allocate(field.layout());
  for (Workspace& ws : workspaces) ws.reserve(config, field.layout(), static_cast<std::int64_t>(args.chunk));
  Gradients grads;
  grads.allocate(field.layout());
  adf::field::Adam adam(field.layout(), adf::field::AdamOptions{});

  auto forward_backward = [&] {
    adf::parallel_for(0, k_chunks, 1, [&](std::int64_t i) {
      const std::size_t b = n * static_cast<std::size_t>(i) / static_cast<std::size_t>(k_chunks);
      const std::size_t e = n * static_cast<std::size_t>(i + 1) / static_cast<std::size_t>(k_chunks);
      Workspace& ws = workspaces[static_cast<std::size_t>(i)];
      for (std::size_t s = b; s < e; s += args.chunk) {
        const std::size_t len = std::min(args.chunk, e - s);
        field.forward(std::span(samples.positions).subspan(s, len), std::span(samples.dirs).subspan(s, len),
                      std::span(sigma).subspan(s, len), std::span(rgb).subspan(s, len), ws);
        field.backward(ws, std::span(dL_dsigma).subspan(s, len), std::span(dL_drgb).subspan(s, len),
                       buffers[static_cast<std::size_t>(i)]);
      }
    });
  };

  std::printf("adf_field_bench: %zu samples along rays, %d threads, block %d, chunk %zu, training MLP %s\n", n,
              args.threads, adf::field::kBlockSize, args.chunk,
              !args.fp32_training && RadianceField::training_network_supported() ? "bf16" : "fp32");
  double best_fb = 1e30, best_reduce = 1e30, best_adam = 1e30, best_step = 1e30, best_step_cpu = 1e30;
  const auto t_train = Clock::now();
  int steps = 0;
  while (steps < 2 || seconds_since(t_train) < args.seconds) {
    const double c0 = process_cpu_seconds();
    const auto t0 = Clock::now();
    if (!args.fp32_training) field.freeze_training_network();  // Adam's step dropped the last one
    forward_backward();
    const auto t1 = Clock::now();
    reduce_gradients(buffers, grads);
    const auto t2 = Clock::now();
    adam.step(field.params(), grads);
    const auto t3 = Clock::now();
    if (steps > 0) {  // the first step warms caches and page-faults the buffers
      best_fb = std::min(best_fb, std::chrono::duration<double>(t1 - t0).count());
      best_reduce = std::min(best_reduce, std::chrono::duration<double>(t2 - t1).count());
      best_adam = std::min(best_adam, std::chrono::duration<double>(t3 - t2).count());
      best_step = std::min(best_step, std::chrono::duration<double>(t3 - t0).count());
      best_step_cpu = std::min(best_step_cpu, process_cpu_seconds() - c0);
    }
    ++steps;
  }
  std::int64_t touched = 0;
  for (std::uint8_t t : grads.chunk_touched) touched += t;
  const auto nd = static_cast<double>(n);
  std::printf("training  (%d steps): step %.1f ms = fwd+bwd %.1f + reduce %.1f + adam %.1f ms (best of each)\n",
              steps, 1e3 * best_step, 1e3 * best_fb, 1e3 * best_reduce, 1e3 * best_adam);
  std::printf("training  throughput: %.3f M samples/s (fwd+bwd+reduce+adam), %.3f M samples/s (fwd+bwd)\n",
              nd / best_step * 1e-6, nd / best_fb * 1e-6);
  std::printf("training  CPU time: %.1f ms per step = %.3f M samples/s per %d busy cores\n", 1e3 * best_step_cpu,
              nd / (best_step_cpu / args.threads) * 1e-6, args.threads);
  std::printf("grid chunks touched per step: %.1f%%\n",
              100.0 * static_cast<double>(touched) / static_cast<double>(grads.chunk_touched.size()));

  if (args.half) field.freeze_inference_grid();  // after the last Adam step, which would drop it
  std::printf("inference grid: %s\n", field.has_inference_grid() ? "fp16 snapshot" : "fp32 parameters");

  // Best wall time and best CPU time (seconds) of repeated runs.
  auto timed = [&](auto&& body) {
    std::pair<double, double> best{1e30, 1e30};
    const auto t_start = Clock::now();
    for (int r = 0; r < 2 || seconds_since(t_start) < args.seconds / 2; ++r) {
      const double c0 = process_cpu_seconds();
      const auto t0 = Clock::now();
      body();
      if (r > 0) best = {std::min(best.first, seconds_since(t0)), std::min(best.second, process_cpu_seconds() - c0)};
    }
    return best;
  };
  const auto t_inf = timed([&] {
    adf::parallel_for_ranges(0, static_cast<std::int64_t>(n), static_cast<std::int64_t>(args.chunk),
                             [&](std::int64_t b, std::int64_t e) {
                               const auto bs = static_cast<std::size_t>(b), len = static_cast<std::size_t>(e - b);
                               field.forward_inference(std::span(samples.positions).subspan(bs, len),
                                                       std::span(samples.dirs).subspan(bs, len),
                                                       std::span(sigma).subspan(bs, len),
                                                       std::span(rgb).subspan(bs, len));
                             });
  });
  const auto t_density = timed([&] {
    adf::parallel_for_ranges(0, static_cast<std::int64_t>(n), static_cast<std::int64_t>(args.chunk),
                             [&](std::int64_t b, std::int64_t e) {
                               const auto bs = static_cast<std::size_t>(b), len = static_cast<std::size_t>(e - b);
                               field.forward_density(std::span(samples.positions).subspan(bs, len),
                                                     std::span(sigma).subspan(bs, len));
                             });
  });
  std::printf("inference throughput: %.3f M samples/s (density+colour), %.3f M samples/s (density only)\n",
              nd / t_inf.first * 1e-6, nd / t_density.first * 1e-6);
  std::printf("inference CPU-time:  %.3f M samples/s (density+colour), %.3f M samples/s (density only) per %d busy cores\n",
              nd / (t_inf.second / args.threads) * 1e-6, nd / (t_density.second / args.threads) * 1e-6, args.threads);
  return 0;
}
