#pragma once
// `adf batch`: the scenes of one shard, each run as a child `adf run` (the same binary) with its
// output in ROOT/<name>/log.txt, J at a time. A scene whose ROOT/<name>/DONE exists is skipped;
// a failing scene is reported and the others go on. Ends with a summary table on stdout and
// ROOT/summary.json (ROOT/summary-shard-<k>-of-<N>.json when sharded, so shards never write
// the same file).
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "adf/app/batch_list.h"
#include "adf/app/run_job.h"

namespace adf::app {

struct BatchJob {
  std::filesystem::path scenes;  // list file or folder (batch_list.h)
  std::filesystem::path out;     // ROOT
  Shard shard;
  int jobs = 1;                  // scenes at once; each gets threads = cores / jobs
  RunJob run;                    // the options every scene runs with (run.threads > 0 overrides)
  // The `adf run` arguments (after SCENE --out DIR) that reproduce every option of a RunJob: the
  // CLI's option schema (tools/adf/job_options.h). Called with `run`, its threads set per scene.
  std::function<std::vector<std::string>(const RunJob&)> run_arguments;

  void check() const;  // InputError naming the bad option
};

// Cores this process may use: SLURM_CPUS_PER_TASK when set, else the CPU affinity mask.
int available_cores();

std::filesystem::path summary_path(const std::filesystem::path& root, const Shard& shard);

// Returns the summary (also written to summary_path): {"shard", "scenes": [{name, path, status
// ("done", "skipped" = done earlier, "failed"), seconds, test_psnr, train_psnr, pairs,
// valid_fraction, log, error}], "failed"}.
nlohmann::json run_batch(const BatchJob& job);

// The table printed at the end, one row a scene.
std::string format_summary_table(const nlohmann::json& summary);

}  // namespace adf::app
