#include "adf/app/batch_job.h"

#include <sched.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <deque>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <thread>

#include "adf/app/progress_line.h"
#include "adf/app/subprocess.h"
#include "adf/core/atomic_file.h"
#include "adf/core/error.h"
#include "adf/core/stop_request.h"

namespace adf::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

struct Running {
  BatchScene scene;
  int ordinal = 0;  // 1-based among the scenes this shard runs
  Clock::time_point start;
  std::unique_ptr<ChildProcess> child;
};

json row_of(const BatchScene& scene, const fs::path& root, const std::string& status) {
  json row = {{"name", scene.name}, {"index", scene.index}, {"path", scene.path.string()}, {"status", status},
              {"log", (root / scene.name / "log.txt").string()}, {"error", nullptr}};
  for (const char* key : kDoneSummaryKeys) row[key] = nullptr;  // filled from DONE (fill_from_done)
  return row;
}

void fill_from_done(json& row, const fs::path& done_file) {
  const json done = json::parse(read_text_file(done_file));
  for (const char* key : kDoneSummaryKeys)
    if (done.contains(key)) row[key] = done[key];
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::unique_ptr<ChildProcess> start_scene(const BatchScene& scene, const BatchJob& job, int threads) {
  const fs::path dir = job.out / scene.name;
  fs::create_directories(dir);
  std::vector<std::string> argv = {self_executable().string(), "run", scene.path.string(), "--out", dir.string()};
  RunJob run = job.run;
  run.threads = threads;
  const std::vector<std::string> options = job.run_arguments(run);
  argv.insert(argv.end(), options.begin(), options.end());
  const fs::path log = dir / "log.txt";
  {
    std::ofstream out(log, std::ios::app);  // every attempt appends, so a restart is visible
    out << "==== adf batch " << timestamp() << ": scene " << scene.index << " (" << scene.name << "):";
    for (const std::string& a : argv) out << ' ' << a;
    out << "\n";
  }
  return std::make_unique<ChildProcess>(argv, log);
}

std::string cell(const json& value, int decimals) {
  if (value.is_null()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value.get<double>());
  return buf;
}

}  // namespace

void BatchJob::check() const {
  if (out.empty()) throw_input_error("adf batch", "--out", "expected the output root folder");
  if (jobs < 1) throw_input_error("adf batch", "--jobs", "expected >= 1 scenes at once");
  if (!run_arguments) throw std::logic_error("BatchJob::run_arguments is not set");
  RunJob probe = run;
  probe.out = out;
  probe.check();
}

int available_cores() {
  if (const char* slurm = std::getenv("SLURM_CPUS_PER_TASK")) {
    const int n = std::atoi(slurm);
    if (n > 0) return n;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

fs::path summary_path(const fs::path& root, const Shard& shard) {
  if (shard.count == 1) return root / "summary.json";
  return root / ("summary-shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".json");
}

json run_batch(const BatchJob& job) {
  job.check();
  const std::vector<BatchScene> all = read_scene_list(job.scenes);
  fs::create_directories(job.out);
  const int threads = job.run.threads > 0 ? job.run.threads : std::max(1, available_cores() / job.jobs);

  std::vector<json> rows;  // in list order
  std::deque<std::pair<BatchScene, std::size_t>> queue;  // scene, row index
  for (const BatchScene& scene : all) {
    if (!job.shard.owns(scene.index)) continue;
    const fs::path done = done_marker_path(job.out / scene.name);
    if (fs::exists(done)) {
      rows.push_back(row_of(scene, job.out, "skipped"));
      fill_from_done(rows.back(), done);
    } else {
      rows.push_back(row_of(scene, job.out, "pending"));
      queue.emplace_back(scene, rows.size() - 1);
    }
  }
  const int to_run = static_cast<int>(queue.size());
  std::fprintf(stderr, "adf batch: shard %d/%d: %zu of %zu scenes, %zu complete earlier (skipped), %d to run, "
               "%d at once with %d threads each\n", job.shard.index, job.shard.count, rows.size(), all.size(),
               rows.size() - queue.size(), to_run, job.jobs, threads);

  std::vector<std::pair<Running, std::size_t>> running;
  int started = 0, failed = 0;
  while ((!queue.empty() && !stop_requested()) || !running.empty()) {
    // A stop request (core/stop_request.h) starts no further scene; the running ones got the
    // signal too (same process group: Slurm and Ctrl-C signal it whole) and stop themselves.
    while (!queue.empty() && static_cast<int>(running.size()) < job.jobs && !stop_requested()) {
      auto [scene, row] = queue.front();
      queue.pop_front();
      Running r{scene, ++started, Clock::now(), nullptr};
      std::fprintf(stderr, "adf batch: [%d/%d] %s: started (%s; log %s)\n", r.ordinal, to_run, scene.name.c_str(),
                   scene.path.c_str(), (job.out / scene.name / "log.txt").c_str());
      try {
        r.child = start_scene(scene, job, threads);
      } catch (const std::exception& e) {
        rows[row]["status"] = "failed";
        rows[row]["error"] = e.what();
        ++failed;
        std::fprintf(stderr, "adf batch: [%d/%d] %s: FAILED to start: %s\n", r.ordinal, to_run, scene.name.c_str(),
                     e.what());
        continue;
      }
      running.emplace_back(std::move(r), row);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (auto it = running.begin(); it != running.end();) {
      Running& r = it->first;
      if (!r.child->poll()) {
        ++it;
        continue;
      }
      json& row = rows[it->second];
      const double seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
      const fs::path done = done_marker_path(job.out / r.scene.name);
      if (r.child->succeeded() && fs::exists(done)) {
        row["status"] = "done";
        fill_from_done(row, done);
        row["seconds"] = seconds;
        std::fprintf(stderr, "adf batch: [%d/%d] %s: done in %s\n", r.ordinal, to_run, r.scene.name.c_str(),
                     format_duration(seconds).c_str());
      } else {
        const std::string error = last_matching_line(job.out / r.scene.name / "log.txt", "adf: error:");
        row["status"] = stop_requested() ? "stopped" : "failed";
        row["seconds"] = seconds;
        row["error"] = r.child->status() + (error.empty() ? "" : ": " + error);
        ++failed;
        std::fprintf(stderr, "adf batch: [%d/%d] %s: FAILED (%s) after %s\n", r.ordinal, to_run,
                     r.scene.name.c_str(), row["error"].get<std::string>().c_str(), format_duration(seconds).c_str());
      }
      it = running.erase(it);
    }
  }

  json summary = {{"shard", {{"index", job.shard.index}, {"count", job.shard.count}}},
                  {"scenes_listed", all.size()},
                  {"failed", failed},
                  {"scenes", rows}};
  write_text_atomically(summary_path(job.out, job.shard), summary.dump(2) + "\n");
  throw_if_stop_requested("adf batch", "the summary lists the scenes that completed; the same command resumes the rest");
  return summary;
}

std::string format_summary_table(const json& summary) {
  std::string table;
  char line[512];
  std::snprintf(line, sizeof line, "%-24s %-8s %9s %9s %10s %6s %6s %11s %9s\n", "scene", "status", "time",
                "test_psnr", "train_psnr", "pairs", "valid", "warp_ratio", "|l-c|_px");
  table += line;
  for (const json& row : summary.at("scenes")) {
    const std::string time = row["seconds"].is_null() ? "-" : format_duration(row["seconds"].get<double>());
    const json& v = row.contains("validation") ? row["validation"] : json(nullptr);
    const json none;
    std::snprintf(line, sizeof line, "%-24s %-8s %9s %9s %10s %6s %6s %11s %9s\n", row["name"].get<std::string>().c_str(),
                  row["status"].get<std::string>().c_str(), time.c_str(), cell(row["test_psnr"], 2).c_str(),
                  cell(row["train_psnr"], 2).c_str(), cell(row["pairs"], 0).c_str(),
                  cell(row["valid_fraction"], 3).c_str(),
                  cell(v.is_object() ? v.value("warp_error_ratio", none) : none, 3).c_str(),
                  cell(v.is_object() ? v.value("label_vs_classical_median_px", none) : none, 3).c_str());
    table += line;
    if (!row["error"].is_null()) table += "    error: " + row["error"].get<std::string>() + "\n";
  }
  return table;
}

}  // namespace adf::app
