// adf batch SCENES --out ROOT [--shard k/N] [--jobs J]: `adf run` over a list of scenes, one
// child process a scene, resumable and shardable (adf/app/batch_job.h).
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "adf/app/batch_job.h"
#include "command.h"
#include "job_options.h"

namespace adf::cli {
namespace {

struct BatchArgs {
  app::BatchJob job;
  std::string scenes, out, shard = "0/1";
};

void setup(CLI::App& parent) {
  auto args = std::make_shared<BatchArgs>();
  CLI::App* cmd = parent.add_subcommand(
      "batch", "Run many scenes (photo folders or posed scenes) to datasets: resumable, shardable, one log a scene");
  cmd->add_option("SCENES", args->scenes, "List file (one scene per line, # comments) or a folder of scene folders")
      ->required();
  cmd->add_option("--out", args->out, "Output root: <scene name>/{scene,model,dataset,log.txt,DONE}, summary.json")
      ->required();
  cmd->add_option("--shard", args->shard, "k/N: run the scenes whose list index i has i mod N == k");
  cmd->add_option("--jobs", args->job.jobs, "Scenes at once (each with threads = cores / jobs)");
  add_run_options(*cmd, args->job.run);  // every one forwarded to each scene's adf run
  cmd->callback([args] {
    args->job.scenes = args->scenes;
    args->job.out = args->out;
    args->job.shard = app::Shard::parse(args->shard);
    args->job.run_arguments = run_arguments;
    const nlohmann::json summary = app::run_batch(args->job);
    std::printf("%s", app::format_summary_table(summary).c_str());
    std::printf("summary: %s\n", app::summary_path(args->job.out, args->job.shard).c_str());
    const int failed = summary["failed"].get<int>();
    if (failed > 0)
      throw std::runtime_error(std::to_string(failed) + " of " + std::to_string(summary["scenes"].size()) +
                               " scenes failed (see their log.txt)");
  });
}

ADF_COMMAND(75, setup);

}  // namespace
}  // namespace adf::cli
