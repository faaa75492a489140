// The options winch-controller and cdpr-sim share, declared once (each program adds its own):
// --robot, --can, --rate, --duration, --from, --to, --controlled, the move options (--law, --shaper, ...), the
// simulated drives' options, --max-cable-speed, --max-cable-accel, --rigid-cables, the telemetry
// options (--lcm-url, --prefix, --log, ...), --quiet.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cdpr/host/app/calibration_options.hpp"
#include "cdpr/host/app/winch_limit_options.hpp"
#include "cdpr/host/lcm/move_options.hpp"
#include "cdpr/host/lcm/telemetry_options.hpp"
#include "cdpr/host/sim/drive_options.hpp"

namespace cdpr::host {

struct ProgramOptions {
  std::string robot_file, can_interface;
  double rate = kDefaultControlRate;  // Hz: SYNC and control (the period: control::control_period_us)
  double duration = 0.0;              // s (0: until the goals are done, or a signal / SHUTDOWN)
  std::vector<double> from;
  std::vector<std::vector<double>> to_groups;
  std::vector<std::string> controlled;  // --controlled (empty: the robot's default), as cdpr plan reads it
  MoveOptions move;
  SimulatedDriveSettings drives;
  TelemetryOptions lcm;
  double max_speed = kDefaultMaxCableSpeed, max_accel = kDefaultMaxCableAccel;  // every move is checked against them
  bool rigid_cables = false;       // judge tensions with rigid cables (the paper's model), not elastic ones
  bool quiet = false;              // no event lines
  bool torque = false;             // the drives' torque actual (0x6077) in their TPDO1
  CalibrationOptions calibration;  // --calibrate (added by the programs when the calibration is built)
};

// What differs between the programs in the shared options: defaults and help.
struct ProgramTraits {
  double rate = kDefaultControlRate;  // Hz, the default --rate
  double min_rate = 50.0;             // Hz
  const char* prefix = "CDPR_SIM_";
  bool from_required = false;
  bool simulation = true;  // a simulation takes unauthenticated LCM commands without --command-key
  const char* robot_help = "robot file (YAML)";
  const char* can_help =
      "SocketCAN interface (vcan0, can0); default: the in-process loopback bus with simulated drives";
  const char* duration_help = "stop after this many seconds (0: until the goals are done, or SIGINT)";
  const char* log_help = "write the telemetry to this LCM log as well";
  const char* telemetry_rate_help = "SETPOINT and DRIVES rate (Hz)";
};

void add_program_options(CLI::App& app, ProgramOptions& o, const ProgramTraits& traits);

// The simulated drives' settings: their speed limit the winch limit (--max-cable-speed) unless
// --drive-max-speed gives one (a drive slower than the limits its moves are checked against faults).
SimulatedDriveSettings simulated_drive_settings(const ProgramOptions& o);

}  // namespace cdpr::host
