#include "command.h"

#include <algorithm>
#include <utility>
#include <vector>

namespace adf::cli {
namespace {
std::vector<std::pair<int, CommandSetup>>& registry() {
  static std::vector<std::pair<int, CommandSetup>> commands;
  return commands;
}
}  // namespace

CommandRegistration::CommandRegistration(int order, CommandSetup setup) {
  registry().emplace_back(order, setup);
}

void setup_all_commands(CLI::App& app) {
  auto commands = registry();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, setup] : commands) setup(app);
}

void add_occupancy_refine_option(CLI::App& cmd, int& factor) {
  cmd.add_option("--occupancy-refine", factor,
                 "Occupancy grid refinement for rendering: 2 (default) or 4; 1 marches the trained grid")
      ->check(CLI::IsMember({1, 2, 4}));
}

void add_fp32_mlp_option(CLI::App& cmd, bool& fp32_mlp) {
  cmd.add_flag("--fp32-mlp", fp32_mlp,
               "Run the MLPs in fp32 (default: bf16 where the CPU has AVX512-BF16; docs/benchmarks.md has the difference)");
}

}  // namespace adf::cli
