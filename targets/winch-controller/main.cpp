// winch-controller: the program that runs on the winch-controller PC.
// Reads the robot file, plans and checks every goal before anything moves (tensions and winch
// limits over the whole dry run), opens the bus (--can IFACE for SocketCAN; by default the in-process
// loopback bus with simulated CiA 402 drives), then runs control::WinchController once per period
// with absolute-time sleeps (SCHED_FIFO and mlockall when permitted), submitting the goals in
// sequence. Telemetry (SETPOINT, DRIVES, MODAL, PLAN, EVENTS, BUS on channels CDPR_*) goes through a
// lock-free ring to a publisher thread that also prints the events; goals and stop/reset/shutdown
// come over LCM (CDPR_COMMAND, e.g. from cdpr-command), planned and checked outside the cycle. On
// SIGINT/SIGTERM, a SHUTDOWN command or at the end of --duration a move in progress is stopped along
// its path (shaped), then the drives are disabled.
// The options both programs share and the loop are host/app's (the runner); this is its own part.
// Exit status: 0 clean; 1 a fault or a refusal at run time; 2 refused before any motion.
#include <CLI/CLI.hpp>

#include "cdpr/host/app/program_options.hpp"
#include "cdpr/host/lcm/telemetry.hpp"
#include "winch_program.hpp"

int main(int argc, char** argv) {
  CLI::App app{"winch-controller: CiA 402 winch drives of a cable robot, cyclic synchronous position"};
  cdpr::host::ProgramOptions options;
  cdpr::host::ProgramTraits traits;
  traits.rate = 500.0;
  traits.min_rate = 10.0;
  traits.simulation = false;
  traits.prefix = cdpr::host::kControllerPrefix;
  traits.robot_help = "robot file (YAML): geometry and winch/drive settings";
  traits.can_help = "SocketCAN interface (vcan0, can0); default: loopback bus with simulated drives";
  traits.duration_help = "stop after this many seconds (0: until SIGINT)";
  traits.log_help = "write the telemetry to this LCM log as well";
  traits.telemetry_rate_help = "SETPOINT and DRIVES rate (Hz)";
  cdpr::host::add_program_options(app, options, traits);
  cdpr::host::WinchOptions winch;
  app.add_flag("--no-realtime", winch.no_realtime, "do not ask for SCHED_FIFO / mlockall");
  app.add_flag("--packed", winch.packed, "two drives' targets per RPDO frame and lean TPDOs (less bus load)");
  app.add_option("--bitrate", winch.bitrate, "CAN bitrate (bit/s) for the bus-load check")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--bus-budget", winch.budget, "refuse a configuration whose cyclic bus load exceeds this")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return cdpr::host::run_winch_controller(options, winch);
}
