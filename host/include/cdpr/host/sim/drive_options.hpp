// The simulated drives' settings as options (cdpr-sim, winch-controller with simulated drives),
// declared once: --drive-time-constant, --drive-max-speed.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "cdpr/host/sim/drive_simulator.hpp"

namespace cdpr::host {

// `speed_default` ends --drive-max-speed's help when its default is not the field's (the programs': the
// winch limit).
inline void add_simulated_drive_options(CLI::App& app, SimulatedDriveSettings& s,
                                        const std::string& speed_default = "") {
  app.add_option("--drive-time-constant", s.time_constant_s,
                 "simulated drives: the position loop's first-order lag behind the interpolated CSP command (s)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  CLI::Option* speed = app.add_option("--drive-max-speed", s.max_speed,
                                      "simulated drives: their own speed limit (m/s of cable)" + speed_default)
                           ->check(CLI::PositiveNumber);
  if (speed_default.empty()) speed->capture_default_str();
}

}  // namespace cdpr::host
