#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself with ADF_COMMAND.
// The command fills an options struct from argv and calls the library; it holds no logic
// of its own beyond printing.
#include <CLI/CLI.hpp>

namespace adf::cli {

using CommandSetup = void (*)(CLI::App& parent);

struct CommandRegistration {
  CommandRegistration(int order, CommandSetup setup);
};

void setup_all_commands(CLI::App& app);

}  // namespace adf::cli

#define ADF_CONCAT_INNER(a, b) a##b
#define ADF_CONCAT(a, b) ADF_CONCAT_INNER(a, b)
// order: position in `adf --help` (pipeline order).
#define ADF_COMMAND(order, setup_fn) \
  static const ::adf::cli::CommandRegistration ADF_CONCAT(adf_command_, __LINE__)(order, setup_fn)
