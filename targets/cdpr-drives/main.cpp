// cdpr-drives: the robot's CiA 402 drives, simulated, as a process of their own on a CAN interface
// (what the real drives are to winch-controller, or to any other CANopen master: python-canopen in
// the interop tests). One VirtualDrive per cable of the robot file (its node id and winch map),
// each on its own SocketCAN socket, answering NMT, SDO (the objects of cdpr-virtual-drive.eds),
// SYNC, PDOs and heartbeats; started at the counts of the cable lengths of --from's equilibrium (as
// winch-controller takes --from; zero counts without).
// With --faults-on-stdin, faults of the drives themselves come as lines on stdin (the bus's own
// faults are tools/vcan/bus_faults.cpp's): "emcy NODE CODE" (an EMCY, then the fault reaction),
// "reboot NODE" (a power cycle: boot-up, pre-operational, factory objects), "heartbeat NODE off|on",
// "tpdo NODE off|on", "freeze NODE on|off" (the motor stops following: a following error).
// Runs until SIGINT/SIGTERM or --duration. Exit status: 0 stopped; 2 bad options or file, or the
// interface cannot be opened.
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cdpr/host/app/command_line.hpp"
#include "cdpr/host/can/socketcan_port.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/sim/drive_options.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

// A drive's reaction without its master (0x605E/0x605A), once it is at rest: what an integrator
// checks when the controller is killed mid-move.
void print_reaction(int node, const cdpr::host::DriveReaction& r, std::uint64_t start_us) {
  std::printf(
      "cdpr-drives: node %d: %s %d at %.3f s from %.0f counts/s, at rest %.1f ms later over %.0f counts "
      "(ramp %.0f counts/s^2)\n",
      node, r.fault ? "fault reaction" : "quick stop option", r.option, (r.started_us - start_us) * 1e-6,
      r.speed_counts_per_s, (r.stopped_us - r.started_us) * 1e-3, r.distance_counts, r.deceleration);
  std::fflush(stdout);
}

std::uint64_t monotonic_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000ull + static_cast<std::uint64_t>(ts.tv_nsec) / 1000;
}

// The drives' start: zero counts, or (as winch-controller takes --from) the lengths of the
// equilibrium at --from's controlled coordinates. False (said on stderr) when --from is not one.
bool start_lengths(const cdpr::Robot& robot, const std::vector<double>& from, cdpr::VecN<double>& lengths) {
  lengths = cdpr::VecN<double>::Zero(robot.n);
  for (int i = 0; i < robot.n; ++i) lengths[i] = robot.cables[i].winch.length_offset;  // zero counts
  if (from.empty()) return true;
  cdpr::Vec6<double> pose;
  for (int k = 0; k < 6; ++k) pose[k] = from[k];
  cdpr::CoordinateSplit controlled;
  cdpr::EquilibriumAnalysis eq;
  cdpr::Status st = cdpr::default_controlled_split(robot.n, controlled);
  if (st == cdpr::Status::kOk) st = cdpr::analyse_at_controlled(robot, controlled, pose, {}, eq);
  if (st == cdpr::Status::kOk) st = cdpr::inverse_kinematics(robot, eq.pose, lengths);
  if (st != cdpr::Status::kOk) {
    std::fprintf(stderr, "error: --from is not a stable equilibrium with taut cables: %s\n", cdpr::status_message(st));
    return false;
  }
  return true;
}

// One fault command (see the top of the file) for the drive of its node; said on stdout.
void inject(cdpr::host::DriveSimulator& drives, const cdpr::Robot& robot, const std::string& line,
            std::uint64_t since_start_us) {
  std::istringstream in(line);
  std::string verb, arg;
  int node = 0;
  if (!(in >> verb >> node)) return;
  in >> arg;
  int i = 0;
  while (i < robot.n && robot.cables[i].winch.node_id != node) ++i;
  const bool on = arg == "on";
  if (i == robot.n) {
    std::printf("cdpr-drives: no drive of node %d: %s\n", node, line.c_str());
  } else {
    cdpr::host::VirtualDrive& d = drives.drive(i);
    if (verb == "emcy")
      d.inject_emergency(static_cast<std::uint16_t>(std::stoul(arg.empty() ? "0x1000" : arg, nullptr, 0)));
    else if (verb == "reboot")
      d.reboot();
    else if (verb == "heartbeat")
      d.stop_heartbeat(!on);
    else if (verb == "tpdo")
      d.silence_tpdo(!on);
    else if (verb == "freeze")
      d.freeze_position(on);
    else
      verb = "unknown command";
    std::printf("cdpr-drives: %.3f s: %s (node %d)\n", since_start_us * 1e-6, line.c_str(), node);
  }
  std::fflush(stdout);
}

// The lines that have arrived on stdin, without waiting; false once stdin is closed.
bool read_commands(std::string& buffer, std::vector<std::string>& lines) {
  pollfd p{0, POLLIN, 0};
  if (poll(&p, 1, 0) <= 0 || !(p.revents & (POLLIN | POLLHUP))) return true;
  char chunk[256];
  const ssize_t n = read(0, chunk, sizeof chunk);
  if (n <= 0) return false;
  buffer.append(chunk, static_cast<size_t>(n));
  for (size_t nl; (nl = buffer.find('\n')) != std::string::npos; buffer.erase(0, nl + 1))
    lines.push_back(buffer.substr(0, nl));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cdpr-drives: the robot's CiA 402 drives, simulated, on a CAN interface"};
  std::string robot_file, can_interface;
  std::vector<double> from;
  double duration = 0.0, tick_us = 250.0;
  cdpr::host::SimulatedDriveSettings settings;
  app.add_option("--robot", robot_file, "robot file (YAML): one drive per cable, its winch's node id and map")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--can", can_interface, "SocketCAN interface (vcan0, can0)")->required();
  app.add_option("--from", from, "pose the platform is at (x y z e1 e2 e3): the drives start at its cable lengths")
      ->expected(6);
  app.add_option("--duration", duration, "stop after this many seconds (0: until SIGINT/SIGTERM)")
      ->capture_default_str();
  app.add_option("--tick-us", tick_us, "how often the drives run (us)")
      ->check(CLI::Range(50.0, 5000.0))
      ->capture_default_str();
  bool faults_on_stdin = false;
  app.add_flag(
      "--faults-on-stdin", faults_on_stdin,
      "read fault commands from stdin: emcy NODE CODE, reboot NODE, heartbeat|tpdo NODE off|on, freeze NODE on|off");
  cdpr::host::add_simulated_drive_options(app, settings);
  if (const int rc = cdpr::host::parse_command_line(app, argc, argv); rc >= 0) return rc;

  const auto loaded = cdpr::host::load_robot_file(robot_file);
  if (!loaded) {
    std::fprintf(stderr, "error: %s\n", loaded.error().message.c_str());
    return cdpr::host::exit_status(cdpr::host::ExitCode::kBadConfiguration);
  }
  const cdpr::Robot& robot = loaded->robot;
  cdpr::VecN<double> lengths;
  if (!start_lengths(robot, from, lengths)) return cdpr::host::exit_status(cdpr::host::ExitCode::kBadConfiguration);
  cdpr::host::DriveSimulator drives;
  auto open = [&]() -> cdpr::host::Result<std::unique_ptr<cdpr::host::CanPort>> {
    auto port = cdpr::host::SocketCanPort::open(can_interface);
    if (!port) return port.error();
    return std::unique_ptr<cdpr::host::CanPort>(std::move(port).value());
  };
  if (const cdpr::host::Error e = drives.init(robot, lengths, open, settings)) {
    std::fprintf(stderr, "error: %s\n", e.message.c_str());
    return cdpr::host::exit_status(e.status);
  }
  std::string nodes;
  for (int i = 0; i < robot.n; ++i) nodes += (i ? "," : "") + std::to_string(robot.cables[i].winch.node_id);
  std::printf("cdpr-drives: %d simulated CiA 402 drives (nodes %s) on %s\n", robot.n, nodes.c_str(),
              can_interface.c_str());
  std::fflush(stdout);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const std::uint64_t start = monotonic_us();
  std::uint64_t next = start;
  std::vector<std::uint64_t> reported(static_cast<size_t>(drives.count()), 0);
  std::string command_buffer;
  std::vector<std::string> commands;
  while (!g_stop && (duration <= 0.0 || monotonic_us() - start < duration * 1e6)) {
    if (faults_on_stdin) {
      faults_on_stdin = read_commands(command_buffer, commands);
      for (const std::string& c : commands) inject(drives, robot, c, monotonic_us() - start);
      commands.clear();
    }
    drives.process(monotonic_us());
    for (int i = 0; i < drives.count(); ++i) {
      const cdpr::host::DriveReaction& r = drives.drive(i).last_reaction();
      if (r.happened && r.stopped_us != 0 && r.started_us != reported[i]) {
        reported[i] = r.started_us;
        print_reaction(robot.cables[i].winch.node_id, r, start);
      }
    }
    next += static_cast<std::uint64_t>(tick_us);
    const std::uint64_t now = monotonic_us();
    if (next <= now) next = now;  // late: run again at once, never a burst of catch-up cycles
    timespec ts{static_cast<time_t>(next / 1000000), static_cast<long>((next % 1000000) * 1000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
  for (int i = 0; i < drives.count(); ++i)
    std::printf("cdpr-drives: node %d: %s, position %d counts\n", robot.cables[i].winch.node_id,
                cdpr::bus::drive_state_name(drives.drive(i).state()), drives.drive(i).position());
  return 0;
}
