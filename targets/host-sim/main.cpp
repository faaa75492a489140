// cdpr-sim: the host simulation. The same control::WinchController as winch-controller, on the
// loopback bus (or a real SocketCAN interface: --can vcan0) with simulated CiA 402 drives, driving
// the elastic 6-DoF plant (host/sim/plant.hpp), in one deterministic lock-step loop:
//   controller step → bus → drives → plant substeps (the plant reads the drives at every substep).
// As fast as possible by default; --realtime paces it to the wall clock. Telemetry and commands over
// LCM (lcm-spy watches it; --lcm-url, channels CDPR_SIM_*), and/or the program's own LCM log
// (--log, stamped with simulated time: byte-for-byte repeatable). Goals from --to, or over LCM.
// At the end: per move, the residual oscillation after arrival measured on the plant beside the
// generator's prediction, the minimum tensions, and the slack events.
// The options both programs share and the loop are host/app's (the runner); this is its own part.
// Exit status: 0 done (slack cables in the plant are reported, not failures); 1 a fault or a refusal at
// run time; 2 refused before any motion, or bad options.
#include <CLI/CLI.hpp>

#include "cdpr/host/app/command_line.hpp"
#include "cdpr/host/app/program_options.hpp"
#include "sim_program.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "cdpr-sim: the host simulation: the controller, simulated CiA 402 drives and an elastic 6-DoF plant, "
      "in lock-step; telemetry and commands over LCM"};
  cdpr::host::ProgramOptions options;
  cdpr::host::ProgramTraits traits;
  traits.from_required = true;
  traits.robot_help = "robot file (YAML); its optional sim section sets the plant";
  traits.can_help = "SocketCAN interface for the controller and the simulated drives (default: loopback)";
  traits.duration_help =
      "simulated seconds (0: until the goals are done); a move still running then stops along its path first";
  traits.log_help = "write the program's own LCM log (simulated time stamps)";
  traits.telemetry_rate_help = "SETPOINT, DRIVES, PLANT rate (Hz)";
  cdpr::host::add_program_options(app, options, traits);
  cdpr::host::SimOptions sim;
  app.add_option("--hold", sim.hold, "seconds after each arrival before the next goal (the residual window)")
      ->capture_default_str();
  app.add_option("--min-tension", sim.min_tension, "refuse a move whose predicted tension falls below this (N)")
      ->capture_default_str();
  app.add_flag("--force", sim.force, "run a move the planner refuses for its tensions (the plant shows why)");
  app.add_option("--ea", sim.ea, "cables' axial stiffness E*A (N); default: the robot file's sim section, else 1e5");
  app.add_option("--cable-damping", sim.cable_damping, "damping ratio of each cable's axial mode; default 0.05");
  app.add_option("--platform-damping", sim.platform_damping, "structural damping: linear (N s/m) angular (N m s/rad)")
      ->expected(2);
  app.add_option("--plant-robot", sim.plant_robot_file,
                 "the robot the plant and the drives are (geometry, inertia, CoM, encoder zeros, sim section); "
                 "the controller, planner and predictions use --robot (\"what if my CoM is 1 cm off?\")")
      ->check(CLI::ExistingFile);
  app.add_flag("--realtime", sim.realtime, "pace the simulation to the wall clock");
  app.add_option("--json", sim.json_path, "write the summary as JSON");
#ifdef CDPR_WITH_CALIBRATION
  cdpr::host::add_calibration_options(app, options.calibration);
#endif
  if (const int rc = cdpr::host::parse_command_line(app, argc, argv); rc >= 0) return rc;
  sim.ea_given = app.count("--ea") > 0;
  sim.damping_given = app.count("--cable-damping") > 0;
  return cdpr::host::run_simulation(options, sim);
}
