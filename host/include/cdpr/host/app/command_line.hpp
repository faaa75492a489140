// Every program's command line is read by CLI11 and fails the one way: a bad option or value exits
// with ExitCode::kBadConfiguration (2), not CLI11's own codes (105 for a bad number); --help exits 0.
#pragma once

#include <CLI/CLI.hpp>

#include "cdpr/host/exit_code.hpp"

namespace cdpr::host {

// Parses argv; returns -1 to go on, or the exit status (0 after --help, 2 after a parse error, whose
// message CLI11 has printed).
inline int parse_command_line(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? exit_status(ExitCode::kDone) : exit_status(ExitCode::kBadConfiguration);
  }
  return -1;
}

}  // namespace cdpr::host
