// The subcommands of `cdpr`: each registers its options on the app and runs when chosen.
#pragma once

#include <CLI/CLI.hpp>

namespace cdpr::cli {

void add_freq_command(CLI::App& app, int& exit_code);
void add_path_command(CLI::App& app, int& exit_code);
void add_plan_command(CLI::App& app, int& exit_code);
void add_shaper_command(CLI::App& app, int& exit_code);
void add_workspace_command(CLI::App& app, int& exit_code);
void add_tune_command(CLI::App& app, int& exit_code);
// estimate, experiment and campaign (Section V).
void add_estimate_command(CLI::App& app, int& exit_code);
// check (a robot file's validity, for the service).
void add_check_command(CLI::App& app, int& exit_code);
// dcf (the CiA 306 DCF of each drive, from the master's configuration).
void add_dcf_command(CLI::App& app, int& exit_code);
// ident (Ceres identification).
void add_ident_command(CLI::App& app, int& exit_code);
// keygen (a command key file).
void add_keygen_command(CLI::App& app, int& exit_code);

}  // namespace cdpr::cli
