#include "cdpr/host/app/program_options.hpp"

namespace cdpr::host {

void add_program_options(CLI::App& app, ProgramOptions& o, const ProgramTraits& t) {
  o.rate = t.rate;
  o.lcm.prefix = t.prefix;
  o.lcm.simulation = t.simulation;
  app.add_option("--robot", o.robot_file, t.robot_help)->required()->check(CLI::ExistingFile);
  app.add_option("--can", o.can_interface, t.can_help);
  app.add_option("--rate", o.rate, "SYNC / control rate (Hz)")
      ->check(finite_range(t.min_rate, 4000.0))
      ->capture_default_str();
  app.add_option("--duration", o.duration, t.duration_help)
      ->check(finite_range(0.0, bounds::kMaxDuration))
      ->capture_default_str();
  CLI::Option* from =
      app.add_option("--from", o.from, "pose the platform is at (x y z e1 e2 e3; its controlled coordinates)")
          ->expected(6);
  if (t.from_required) from->required();
  app.add_option("--to", o.to_groups, "goals in sequence, 6 numbers each (repeat --to, or list them)")
      ->expected(6, 600);
  app.add_option("--controlled", o.controlled,
                 "the coordinates the user controls, n of x y z e1 e2 e3 (or 0..5): those of --from, --to and every "
                 "goal over LCM; default per n (x y z e3 for 4 cables), as in cdpr plan")
      ->expected(1, 6);
  add_move_options(app, o.move);
  o.drives.max_speed = 0.0;  // unset: the winch limit (simulated_drive_settings)
  add_simulated_drive_options(app, o.drives, "; default: --max-cable-speed");
  add_winch_limit_options(app, o.max_speed, o.max_accel);
  app.add_flag("--rigid-cables,--rigid-prediction", o.rigid_cables,
               "judge a move's tensions with rigid cables (the paper's model) instead of the elastic ones of the robot "
               "file (or of the plant)");
  add_telemetry_options(app, o.lcm, t.log_help, t.telemetry_rate_help);
  app.add_flag("--quiet", o.quiet, "no event lines (the summary is still printed)");
  app.add_flag(
      "--torque", o.torque,
      "map each drive's torque actual (0x6077, per mille of 0x6076) into its TPDO1 at every SYNC (2 bytes more "
      "per drive; counted in the bus load; reported per drive at the end)");
}

SimulatedDriveSettings simulated_drive_settings(const ProgramOptions& o) {
  SimulatedDriveSettings s = o.drives;
  if (!(s.max_speed > 0.0)) s.max_speed = o.max_speed;
  return s;
}

}  // namespace cdpr::host
