// cdpr: the command-line front end of the model (design.md §4).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "cdpr/host/app/command_line.hpp"
#include "cdpr/host/io/atomic_file.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cdpr: statics, natural frequencies and planning for underactuated cable-driven parallel robots"};
  app.require_subcommand(1);
  int exit_code = 0;
  cdpr::cli::add_freq_command(app, exit_code);
  cdpr::cli::add_path_command(app, exit_code);
  cdpr::cli::add_plan_command(app, exit_code);
  cdpr::cli::add_shaper_command(app, exit_code);
  cdpr::cli::add_workspace_command(app, exit_code);
  cdpr::cli::add_tune_command(app, exit_code);
  cdpr::cli::add_estimate_command(app, exit_code);
  cdpr::cli::add_ident_command(app, exit_code);
  cdpr::cli::add_check_command(app, exit_code);
  cdpr::cli::add_keygen_command(app, exit_code);
  cdpr::cli::add_dcf_command(app, exit_code);
  if (const int rc = cdpr::host::parse_command_line(app, argc, argv); rc >= 0) return rc;
  // What went to stdout (--json, the text) must have arrived: a full disk or a closed pipe is exit 1.
  if (const cdpr::host::Error e = cdpr::host::flush_stdout()) {
    std::fprintf(stderr, "error: %s\n", e.message.c_str());
    return 1;
  }
  return exit_code;
}
