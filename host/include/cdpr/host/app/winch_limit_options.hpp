// The winch limits every move is checked against, as the programs (winch-controller, cdpr-sim) and
// the cdpr tools that plan or configure for them (tune, dcf) take them: one default, one pair of
// options. Header-only: the tools use it without linking the runner.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace cdpr::host {

// Hz: the SYNC / control rate every program and tool defaults to (winch-controller, cdpr-sim, tune, plan,
// dcf): 4 drives at 1 kHz load a 1 Mbit/s bus to 90 %, over winch-controller's 70 % budget.
inline constexpr double kDefaultControlRate = 500.0;
inline constexpr double kDefaultMaxCableSpeed = 1.5;   // m/s of cable
inline constexpr double kDefaultMaxCableAccel = 10.0;  // m/s² of cable (also the drives' quick-stop ramp 0x6085)

// --max-cable-speed and --max-cable-accel; `why` ends each help text (what the limit is used for here).
inline void add_winch_limit_options(CLI::App& app, double& max_speed, double& max_accel, const std::string& why = "") {
  app.add_option("--max-cable-speed", max_speed, "winch limit: cable speed (m/s)" + why)
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-cable-accel", max_accel, "winch limit: cable acceleration (m/s^2)" + why)
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

}  // namespace cdpr::host
