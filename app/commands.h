#pragma once
/// \file commands.h
/// Subcommands of the `rfeps` executable. Each registers itself on the CLI11 app and returns the
/// handle of its subcommand; main() runs whichever was selected.

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace rfeps::app {

/// A registered subcommand: CLI11 fills its options, `run` executes it (throws on error).
struct Command {
  CLI::App* sub = nullptr;
  std::function<void()> run;
};

Command add_shapes_command(CLI::App& app);
Command add_sample_command(CLI::App& app);
Command add_consolidate_command(CLI::App& app);
Command add_eval_command(CLI::App& app);
Command add_batch_command(CLI::App& app);
Command add_report_command(CLI::App& app);
Command add_reconstruct_command(CLI::App& app);
Command add_run_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_slurm_command(CLI::App& app);

}  // namespace rfeps::app
