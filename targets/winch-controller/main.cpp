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
// The drives are enabled only by an authenticated ENABLE command or --enable-on-start, never by a
// (re)start itself. Only the control thread is SCHED_FIFO (--cpu N pins it); it never prints: its lines
// go through the ring to the publisher thread.
// Exit status: 0 clean or a commanded shutdown; 1 a fault or a refusal at run time; 2 bad
// configuration (refused before any motion); 3 transient (the CAN interface or the network not up yet,
// retried in-process first: 0.5, 1, 2, 4 s).
#include <CLI/CLI.hpp>

#include "cdpr/host/app/command_line.hpp"
#include "cdpr/host/app/program_options.hpp"
#include "cdpr/host/lcm/telemetry.hpp"
#include "winch_program.hpp"

int main(int argc, char** argv) {
  CLI::App app{"winch-controller: CiA 402 winch drives of a cable robot, cyclic synchronous position",
               "winch-controller"};
  app.footer(
      "Exit status: 0 clean or a commanded shutdown; 1 a fault or a refusal at run time (restarting leaves the drives "
      "disabled); 2 bad configuration (do not restart); 3 transient: the CAN interface or the network not up yet "
      "(retried 5 times over 7.5 s first).");
  cdpr::host::ProgramOptions options;
  cdpr::host::ProgramTraits traits;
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
  app.add_flag("--enable-on-start", winch.enable_on_start,
               "enable the drives at start; without it they stay disabled until an authenticated ENABLE command "
               "(cdpr-command enable), after every (re)start");
  app.add_option("--cpu", winch.cpu, "pin the control thread (the only SCHED_FIFO one) to this CPU")
      ->check(CLI::Range(0, 1023));
  app.add_flag("--packed", winch.packed, "two drives' targets per RPDO frame and lean TPDOs (less bus load)");
  app.add_option("--bitrate", winch.bitrate, "CAN bitrate (bit/s) for the bus-load check")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--bus-budget", winch.budget, "refuse a configuration whose cyclic bus load exceeds this")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
#ifdef CDPR_WITH_CALIBRATION
  cdpr::host::add_calibration_options(app, options.calibration);
#endif
  if (const int rc = cdpr::host::parse_command_line(app, argc, argv); rc >= 0) return rc;
  return cdpr::host::run_winch_controller(options, winch);
}
