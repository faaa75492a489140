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
// Exit status: 0 clean; 1 a fault or a refusal at run time; 2 refused before any motion.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <sched.h>
#include <sys/mman.h>

#include "cdpr/host/can/can_port.hpp"
#include "cdpr/host/can/socketcan_port.hpp"
#include "cdpr/bus/bus_load.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/control/event_text.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/telemetry.hpp"
#include "cdpr/host/lcm/move_options.hpp"
#include "cdpr/host/sim/drive_options.hpp"
#include "cdpr/host/lcm/telemetry_options.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::uint64_t monotonic_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000ull + static_cast<std::uint64_t>(ts.tv_nsec) / 1000;
}

void log(double t, const std::string& what) {
  std::printf("[%9.3f s] %s\n", t, what.c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"winch-controller: CiA 402 winch drives of a cable robot, cyclic synchronous position"};
  std::string robot_file, can_interface;
  double rate = 500.0, duration = 0.0;
  std::vector<double> from;
  std::vector<std::vector<double>> to_groups;
  cdpr::host::MoveOptions move;
  cdpr::host::SimulatedDriveSettings drive_settings;
  double max_speed = 1.5, max_accel = 10.0;
  bool no_realtime = false, packed = false;
  double bitrate = 1e6, budget = 0.70;
  cdpr::host::TelemetryOptions lcm;
  lcm.prefix = cdpr::host::kControllerPrefix;
  bool quiet = false, rigid_cables = false;
  app.add_option("--robot", robot_file, "robot file (YAML): geometry and winch/drive settings")->required()->check(CLI::ExistingFile);
  app.add_option("--can", can_interface, "SocketCAN interface (vcan0, can0); default: loopback bus with simulated drives");
  app.add_option("--rate", rate, "SYNC / control rate (Hz)")->check(cdpr::host::finite_range(10.0, 4000.0))->capture_default_str();
  app.add_option("--duration", duration, "stop after this many seconds (0: until SIGINT)")->check(cdpr::host::finite_range(0.0, cdpr::host::bounds::kMaxDuration))->capture_default_str();
  app.add_option("--from", from, "pose the platform is at (x y z e1 e2 e3; simulated drives start there)")->expected(6);
  app.add_option("--to", to_groups, "goals in sequence, 6 numbers each (repeat --to, or list them)")->expected(6, 600);
  cdpr::host::add_move_options(app, move);
  cdpr::host::add_simulated_drive_options(app, drive_settings);
  app.add_option("--max-cable-speed", max_speed, "winch limit: cable speed (m/s)")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--max-cable-accel", max_accel, "winch limit: cable acceleration (m/s^2)")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_flag("--no-realtime", no_realtime, "do not ask for SCHED_FIFO / mlockall");
  app.add_flag("--packed", packed, "two drives' targets per RPDO frame and lean TPDOs (less bus load)");
  app.add_option("--bitrate", bitrate, "CAN bitrate (bit/s) for the bus-load check")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--bus-budget", budget, "refuse a configuration whose cyclic bus load exceeds this")->check(CLI::Range(0.05, 1.0))->capture_default_str();
  cdpr::host::add_telemetry_options(app, lcm, "write the telemetry to this LCM log as well", "SETPOINT and DRIVES rate (Hz)");
  app.add_flag("--rigid-cables", rigid_cables, "judge a move's tensions with rigid cables (the paper's model) instead of the robot file's elastic ones");
  app.add_flag("--quiet", quiet, "no event lines (planning, bus and the final summary are still printed)");
  CLI11_PARSE(app, argc, argv);

  const auto loaded = cdpr::host::load_robot_file(robot_file);
  if (!loaded) {
    std::fprintf(stderr, "error: %s\n", loaded.error().message.c_str());
    return 2;
  }
  for (const std::string& w : loaded->warnings) std::fprintf(stderr, "warning: %s: %s\n", robot_file.c_str(), w.c_str());
  if (!loaded->winch_given) {
    if (!can_interface.empty()) {
      std::fprintf(stderr, "error: %s: a cable has no winch entry (node_id, drum_radius, gear_ratio, counts_per_rev, sign, "
                           "length_offset): real drives need them\n", robot_file.c_str());
      return 2;
    }
    std::fprintf(stderr, "warning: %s: a cable has no winch entry: the simulated drives use the defaults (node id = "
                         "cable index + 1, drum radius 0.02 m, 4096 counts per turn)\n", robot_file.c_str());
  }
  const cdpr::Robot& robot = loaded->robot;
  const int n = robot.n;
  std::vector<cdpr::Vec6<double>> goals;
  {
    std::vector<double> flat;
    for (const auto& g : to_groups) flat.insert(flat.end(), g.begin(), g.end());
    if (flat.size() % 6 != 0) {
      std::fprintf(stderr, "error: --to takes goals of 6 numbers each (x y z e1 e2 e3), got %zu numbers\n", flat.size());
      return 2;
    }
    for (size_t k = 0; k < flat.size(); k += 6) {
      cdpr::Vec6<double> g;
      for (int j = 0; j < 6; ++j) g[j] = flat[k + j];
      goals.push_back(g);
    }
  }
  if (!goals.empty() && from.empty()) {
    std::fprintf(stderr, "error: --to needs --from (the pose the platform is at)\n");
    return 2;
  }

  // The bus configuration, and the controller whose limits every move is checked against.
  cdpr::control::ControllerConfig config;
  config.master.drives = n;
  config.master.sync_period_us = static_cast<std::uint32_t>(1e6 / rate);
  config.master.packed = packed;
  for (int i = 0; i < n; ++i) {
    config.master.drive[i].winch.params = robot.cables[i].winch;
    config.master.drive[i].winch.limits = cdpr::bus::WinchLimits{max_speed, max_accel};
  }
  cdpr::bus::BusLoad load;
  {
    cdpr::bus::BusConfig bc{n, rate, bitrate, packed, 1000.0 / config.master.heartbeat_period_ms,
                            1000.0 / config.master.master_heartbeat_ms};
    if (cdpr::bus::check_bus_load(bc, load, budget) != cdpr::Status::kOk) {
      bc.packed = true;
      const cdpr::bus::BusLoad with_packing = cdpr::bus::bus_load(bc, budget);
      std::fprintf(stderr,
                   "error: %d drives at %.0f Hz load the %.0f kbit/s bus to %.1f%% (budget %.0f%%); %.0f Hz would fit%s\n",
                   n, rate, bitrate / 1e3, 100 * load.load, 100 * budget, load.max_rate_hz,
                   packed ? "" : (with_packing.load <= budget ? ", or --packed (" + std::to_string(static_cast<int>(100 * with_packing.load)) + "%)" : std::string()).c_str());
      return 2;
    }
    log(0, "bus load " + std::to_string(static_cast<int>(1000 * load.load) / 10.0).substr(0, 4) + "% of " +
               std::to_string(static_cast<int>(bitrate / 1000)) + " kbit/s" + (packed ? " (packed)" : ""));
  }
  auto controller = std::make_unique<cdpr::control::WinchController>();
  if (controller->init(robot, config) != cdpr::Status::kOk) {
    std::fprintf(stderr, "error: invalid drive configuration (node ids 1..127, distinct, not the master's 127)\n");
    return 2;
  }

  // Every move planned and checked before anything moves; each starts where the last one leaves the
  // winches (the equilibrium at its held lengths).
  cdpr::Vec6<double> start_pose = cdpr::Vec6<double>::Zero();
  cdpr::CoordinateSplit controlled;
  cdpr::default_controlled_split(n, controlled);
  if (!from.empty()) {
    for (int k = 0; k < 6; ++k) start_pose[k] = from[k];
    cdpr::EquilibriumAnalysis eq;
    const cdpr::Status st = cdpr::analyse_at_controlled(robot, controlled, start_pose, {}, eq);
    if (st != cdpr::Status::kOk) {
      std::fprintf(stderr, "error: --from is not a stable equilibrium with taut cables: %s\n", cdpr::status_message(st));
      return 2;
    }
    start_pose = eq.pose;
  }
  // How every goal is planned, from the options or over LCM (cdpr-command).
  cdpr::host::MoveDefaults defaults;
  move.apply(defaults);
  defaults.hold_time = 1.0;
  defaults.control_period = config.master.sync_period_us * 1e-6;
  // Tensions judged on elastic cables (the robot file's sim section: EA, damping), as the plant has them.
  if (!rigid_cables) defaults.elasticity = cdpr::host::cable_elasticity(loaded->sim);
  std::vector<std::unique_ptr<cdpr::control::CheckedMove>> moves;
  std::vector<cdpr::host::PlanRecord> plans;  // for the PLAN channel
  cdpr::Vec6<double> at = start_pose;
  for (size_t k = 0; k < goals.size(); ++k) {
    if (cdpr::null_move(at, goals[k], controlled)) {
      std::printf("goal %zu: nothing to do: its controlled coordinates are where the platform is then (skipped)\n", k + 1);
      continue;
    }
    const cdpr::MoveRequest req = defaults.request(at, goals[k], controlled);
    cdpr::host::PlanRecord record;
    cdpr::Plan& plan = record.plan;
    cdpr::PlanReport& report = record.report;
    auto move = std::make_unique<cdpr::control::CheckedMove>();
    cdpr::Status st = cdpr::plan_move(robot, req, plan, report);
    if (st == cdpr::Status::kOk) st = cdpr::control::check_move(robot, controller->limits(), plan, *move);
    record.check = move->report();
    record.text = "accepted";
    if (st != cdpr::Status::kOk) {
      const std::string why = move->report().status == st
                                  ? cdpr::host::refusal_text(robot, move->report(), "--max-cable-speed", "--max-cable-accel")
                                  : cdpr::status_message(st);
      std::fprintf(stderr, "error: move %zu is refused before any motion: %s\n", k + 1, why.c_str());
      return 2;
    }
    {
      char b[320];
      const cdpr::TensionPrediction& tp = move->report().tensions;
      std::snprintf(b, sizeof b,
                    "move %zu planned: %.3f s, frequencies %.3f-%.3f Hz, shaper of %d impulses; lowest tension %.2f N "
                    "(cable %s, %s cables)",
                    k + 1, plan.motion.duration(), report.f_min, report.f_max, plan.motion.shaper.count,
                    tp.min_tension[tp.worst_cable], robot.cables[tp.worst_cable].name, tp.elastic ? "elastic" : "rigid");
      log(0, b);
    }
    cdpr::EquilibriumAnalysis next;
    st = cdpr::analyse_at_lengths(robot, move->report().tensions.held_lengths, plan.goal, {}, next);
    at = st == cdpr::Status::kOk ? next.pose : plan.goal;
    moves.push_back(std::move(move));
    plans.push_back(record);
  }

  // The bus: SocketCAN, or the loopback bus with one simulated drive per cable.
  cdpr::host::LoopbackBus loopback;  // before the ports attached to it
  std::unique_ptr<cdpr::host::CanPort> port;
  cdpr::host::DriveSimulator drives;
  bool simulated = false;
  if (can_interface.empty()) {
    port = loopback.attach();
    cdpr::VecN<double> lengths = cdpr::VecN<double>::Zero(n);
    for (int i = 0; i < n; ++i) lengths[i] = robot.cables[i].winch.length_offset;  // zero counts
    if (!from.empty()) cdpr::inverse_kinematics(robot, start_pose, lengths);
    std::string error;
    if (!drives.init(robot, lengths, [&] { return loopback.attach(); }, error, drive_settings)) {
      std::fprintf(stderr, "error: %s\n", error.c_str());
      return 2;
    }
    simulated = true;
    log(0, "bus: in-process loopback with " + std::to_string(n) + " simulated CiA 402 drives");
  } else {
    std::string error;
    auto sc = cdpr::host::SocketCanPort::open(can_interface, error);
    if (!sc) {
      std::fprintf(stderr, "error: %s\n", error.c_str());
      return 2;
    }
    port = std::move(sc);
    log(0, "bus: SocketCAN " + can_interface);
  }

  if (!no_realtime) {
    sched_param sp{};
    sp.sched_priority = 80;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) log(0, "real time: SCHED_FIFO priority 80");
    else log(0, std::string("real time: SCHED_FIFO not permitted (") + std::strerror(errno) + "), running best effort");
    if (cdpr::host::lock_current_memory() == 0) log(0, "real time: memory locked (what exists now: not LCM's later buffers)");
    else log(0, std::string("real time: mlockall not permitted (") + std::strerror(errno) + ")");
  }
  // Telemetry and commands: threads of their own, fed from the cycle without locks or heap.
  cdpr::host::TelemetryConfig tc;
  lcm.apply(tc);
  tc.print_events = !quiet;
  tc.control_period = config.master.sync_period_us * 1e-6;
  tc.bus_load = load.load;
  cdpr::host::Telemetry telemetry;
  {
    std::string error;
    if (!telemetry.start(tc, robot, error)) {
      std::fprintf(stderr, "error: %s (or --no-lcm)\n", error.c_str());
      return 2;
    }
  }
  cdpr::host::CommandListener listener;
  if (!lcm.no_lcm) {
    std::string error;
    if (!listener.start(telemetry, robot, controller->limits(), defaults, error)) {
      std::fprintf(stderr, "error: %s\n", error.c_str());
      return 2;
    }
    log(0, "LCM: " + lcm.url + ", channels " + lcm.prefix + "* (commands on " + lcm.prefix + "COMMAND)");
  }
  for (auto& p : plans) telemetry.publish_plan(p);
  telemetry.flush();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  using cdpr::control::ControllerState;
  controller->start();
  size_t next_move = 0;
  bool exiting = false, shut = false, trouble = false;
  std::string exit_cause;
  int drain = 0;
  const std::uint64_t period_ns = static_cast<std::uint64_t>(1e9 / rate);
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const std::uint64_t t0 = monotonic_us();
  cdpr::bus::FrameBuffer rx, tx;
  std::uint64_t late = 0, cycles = 0, skipped = 0;
  std::int64_t peak_following[cdpr::kMaxCables] = {};
  for (;;) {
    // The control clock starts at 1 ms (as the simulation's): event times read as time since start.
    const std::uint64_t now = monotonic_us() - t0 + 1000;
    const double t = now * 1e-6;
    if (!lcm.no_lcm) listener.deliver(*controller);
    rx.clear();
    port->receive(rx);
    tx.clear();
    const ControllerState before = controller->state();
    controller->step(now, rx.frames, rx.count, tx);
    // A fault in this step: frames still queued from earlier cycles are stale; the quick stop is not.
    if (controller->state() == ControllerState::kFault && before != ControllerState::kFault) port->discard_pending();
    for (int k = 0; k < tx.count; ++k) port->send(tx.frames[k]);
    if (simulated) drives.process(now);

    // Events go to the publisher thread (which prints them); telemetry; the listener's snapshot.
    cdpr::control::Event e;
    while (controller->pop_event(e)) {
      if (e.code == cdpr::control::EventCode::kFault || e.code == cdpr::control::EventCode::kMoveRefused ||
          e.code == cdpr::control::EventCode::kCommandRefused)
        trouble = true;
      telemetry.push_event(e);
    }
    telemetry.after_step(now, *controller, cycles, late);
    for (int i = 0; i < n; ++i) {  // the per-drive summary's peak following error (counts), while enabled
      const cdpr::bus::DriveStatus& ds = controller->master().drive(i);
      if (ds.state != cdpr::bus::DriveState::kOperationEnabled) continue;
      const std::int64_t fe = static_cast<std::int64_t>(ds.target_counts) - ds.actual_counts;
      peak_following[i] = std::max(peak_following[i], fe < 0 ? -fe : fe);
    }
    if (!lcm.no_lcm) listener.observe(now, *controller);
    ++cycles;

    // Outside the cycle: the next goal, the way out.
    if (controller->dropped_events() > 0 && cycles % 1000 == 0)
      log(t, std::to_string(controller->dropped_events()) + " events were dropped (queue full)");
    if (!exiting && controller->state() == ControllerState::kHolding && next_move < moves.size()) {
      if (controller->submit(*moves[next_move]) == cdpr::Status::kOk) ++next_move;
    }
    if (!shut && controller->state() == ControllerState::kShutdown) {  // a SHUTDOWN command
      exiting = shut = true;
      exit_cause = "shutdown command";
      log(t, "shutdown command: the drives are disabled");
    }
    if (!exiting && (g_stop || (duration > 0 && t >= duration))) {
      exiting = true;
      exit_cause = g_stop ? "signal" : "duration reached";
      if (controller->state() == ControllerState::kMoving) {
        log(t, exit_cause + ": stopping the move along its path first");
        controller->stop_move();
      }
    }
    if (exiting && !shut && controller->state() != ControllerState::kMoving &&
        controller->state() != ControllerState::kStopping) {
      shut = true;
      log(t, exit_cause + ": disabling the drives");
      if (controller->shutdown() != cdpr::Status::kOk) break;  // never brought up
    }
    if (shut && controller->state() == ControllerState::kShutdown && ++drain > 3) break;  // last frames delivered

    // Absolute-time sleep to the next period.
    next.tv_nsec += static_cast<long>(period_ns);
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    timespec now_ts;
    clock_gettime(CLOCK_MONOTONIC, &now_ts);
    const std::int64_t behind_ns = (static_cast<std::int64_t>(now_ts.tv_sec) - next.tv_sec) * 1000000000LL +
                                   (now_ts.tv_nsec - next.tv_nsec);
    if (behind_ns > 0) {
      ++late;
      // More than a period behind (a stall): start again from now rather than catch up in a burst of
      // back-to-back cycles, whose SYNCs would come faster than the drives interpolate (each CSP
      // drive moves to a target over one period): the missed periods are dropped, the move runs
      // that much later (its clock is the step count).
      if (behind_ns > static_cast<std::int64_t>(period_ns)) {
        skipped += static_cast<std::uint64_t>(behind_ns / static_cast<std::int64_t>(period_ns));
        next = now_ts;
      }
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  if (!lcm.no_lcm) listener.stop();
  telemetry.stop();  // every event printed and published before the summary
  for (int i = 0; i < drives.count(); ++i)
    if (drives.drive(i).state() != cdpr::bus::DriveState::kSwitchOnDisabled) {
      log(0, "warning: a simulated drive is still enabled");
      return 1;
    }
  // Per drive: where it ended, and how closely it followed.
  for (int i = 0; i < n; ++i) {
    const cdpr::bus::DriveStatus& ds = controller->master().drive(i);
    const double per_count = 1.0 / std::fabs(robot.cables[i].winch.counts_per_metre());
    std::printf("drive %d (cable %s, node %d): final length %.4f m (%d counts), peak following error %.3f mm (%lld counts); "
                "last move peak %.3f m/s, %.3f m/s^2\n",
                i + 1, robot.cables[i].name, robot.cables[i].winch.node_id, controller->master().actual_length(i),
                ds.actual_counts, peak_following[i] * per_count * 1e3, static_cast<long long>(peak_following[i]),
                controller->peaks().rate[i], controller->peaks().accel[i]);
  }
  std::printf("stopped %s after %llu cycles (%llu late, %llu periods dropped after stalls); %u moves completed (%zu given, %llu by command); drives disabled; "
              "%llu messages published, %llu dropped\n",
              trouble ? "after a fault or a refusal" : "cleanly", static_cast<unsigned long long>(cycles),
              static_cast<unsigned long long>(late), static_cast<unsigned long long>(skipped), controller->moves_completed(),
              moves.size(),
              static_cast<unsigned long long>(lcm.no_lcm ? 0 : listener.submitted()),
              static_cast<unsigned long long>(telemetry.published()), static_cast<unsigned long long>(telemetry.dropped()));
  return trouble ? 1 : 0;
}
