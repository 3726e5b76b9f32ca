// rfeps: the command-line front end. Errors go to stderr with a non-zero exit code.
#include "app/commands.h"
#include "core/allocator.h"
#include "core/log.h"

#include <exception>
#include <iostream>
#include <vector>

int main(int argc, char** argv) {
  rfeps::tune_allocator();
  CLI::App app{"rfeps: feature-line equipped surface reconstruction from noisy point clouds "
               "(Xu et al., ACM TOG 41(6), 2022), with evaluation and benchmarking"};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log progress information to stderr");

  std::vector<rfeps::app::Command> commands = {
      rfeps::app::add_shapes_command(app),
      rfeps::app::add_sample_command(app),
      rfeps::app::add_consolidate_command(app),
      rfeps::app::add_reconstruct_command(app),
      rfeps::app::add_run_command(app),
      rfeps::app::add_render_command(app),
      rfeps::app::add_eval_command(app),
      rfeps::app::add_batch_command(app),
      rfeps::app::add_report_command(app),
      rfeps::app::add_slurm_command(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  rfeps::set_log_level(verbose ? rfeps::LogLevel::Info : rfeps::LogLevel::Warning);
  try {
    for (auto& c : commands)
      if (c.sub->parsed()) c.run();
  } catch (const std::exception& e) {
    std::cerr << "rfeps: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
