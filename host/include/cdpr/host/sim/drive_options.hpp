// The simulated drives' settings as options (cdpr-sim, winch-controller with simulated drives),
// declared once: --drive-time-constant, --drive-max-speed.
#pragma once

#include <CLI/CLI.hpp>

#include "cdpr/host/sim/drive_simulator.hpp"

namespace cdpr::host {

inline void add_simulated_drive_options(CLI::App& app, SimulatedDriveSettings& s) {
  app.add_option("--drive-time-constant", s.time_constant_s,
                 "simulated drives: the position loop's first-order lag behind the interpolated CSP command (s)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--drive-max-speed", s.max_speed, "simulated drives: their own speed limit (m/s of cable)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

}  // namespace cdpr::host
