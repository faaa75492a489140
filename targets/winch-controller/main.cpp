// winch-controller: the program that runs on the winch-controller PC.
// Reads the robot file, opens the bus (--can IFACE for SocketCAN; by default the in-process loopback
// bus with simulated CiA 402 drives), brings the drives up, then every cycle (absolute-time sleeps
// with clock_nanosleep; SCHED_FIFO and mlockall when permitted) holds position or streams the
// setpoints of a planned move (--to POSE). Logs every state transition; on SIGINT/SIGTERM or at the
// end of --duration it disables the drives and exits cleanly.
#include <atomic>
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

#include "can/can_port.hpp"
#include "can/socketcan_port.hpp"
#include "cdpr/bus/bus_load.hpp"
#include "cdpr/bus/drive_master.hpp"
#include "cdpr/motion/planner.hpp"
#include "config/robot_file.hpp"
#include "sim/virtual_drive.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::uint64_t monotonic_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000ull + static_cast<std::uint64_t>(ts.tv_nsec) / 1000;
}

// Peak cable speed over a dry run (finite differences of the streamed lengths).
struct PeakRate : cdpr::SetpointObserver {
  double period = 1e-3;
  bool first = true;
  cdpr::VecN<double> last, peak;
  cdpr::Status observe(const cdpr::Setpoint& s) override {
    if (first) {
      peak = cdpr::VecN<double>::Zero(s.lengths.size());
      first = false;
    } else {
      for (int i = 0; i < s.lengths.size(); ++i) peak[i] = std::max(peak[i], std::abs(s.lengths[i] - last[i]) / period);
    }
    last = s.lengths;
    return cdpr::Status::kOk;
  }
};

void log(double t, const std::string& what) { std::printf("[%9.3f s] %s\n", t, what.c_str()); std::fflush(stdout); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"winch-controller: CiA 402 winch drives of a cable robot, cyclic synchronous position"};
  std::string robot_file, can_interface;
  double rate = 500.0, duration = 0.0;
  std::vector<double> from, to;
  double T = 1.5, alpha = 0.2;
  double max_speed = 1.5, max_accel = 10.0;
  bool no_realtime = false, packed = false;
  double bitrate = 1e6, budget = 0.70;
  app.add_option("--robot", robot_file, "robot file (YAML): geometry and winch/drive settings")->required()->check(CLI::ExistingFile);
  app.add_option("--can", can_interface, "SocketCAN interface (vcan0, can0); default: loopback bus with simulated drives");
  app.add_option("--rate", rate, "SYNC / control rate (Hz)")->check(CLI::Range(10.0, 4000.0));
  app.add_option("--duration", duration, "stop after this many seconds (0: until SIGINT)");
  app.add_option("--from", from, "pose the platform is at (x y z e1 e2 e3; simulated drives start there)")->expected(6);
  app.add_option("--to", to, "execute a shaped move to this pose once the drives are enabled")->expected(6);
  app.add_option("--T", T, "trapezoid duration (s)");
  app.add_option("--alpha", alpha, "trapezoid acceleration fraction");
  app.add_option("--max-cable-speed", max_speed, "winch limit: cable speed (m/s)")->check(CLI::PositiveNumber);
  app.add_option("--max-cable-accel", max_accel, "winch limit: cable acceleration (m/s^2)")->check(CLI::PositiveNumber);
  app.add_flag("--no-realtime", no_realtime, "do not ask for SCHED_FIFO / mlockall");
  app.add_flag("--packed", packed, "two drives' targets per RPDO frame and lean TPDOs (less bus load)");
  app.add_option("--bitrate", bitrate, "CAN bitrate (bit/s) for the bus-load check")->check(CLI::PositiveNumber);
  app.add_option("--bus-budget", budget, "refuse a configuration whose cyclic bus load exceeds this")->check(CLI::Range(0.05, 1.0));
  CLI11_PARSE(app, argc, argv);

  const auto loaded = cdpr::host::load_robot_file(robot_file);
  if (!loaded.ok) {
    std::fprintf(stderr, "error: %s\n", loaded.error.message().c_str());
    return 2;
  }
  const cdpr::Robot& robot = loaded.robot;
  const int n = robot.n;

  // The move, planned (and its tensions checked) before anything moves.
  std::unique_ptr<cdpr::Plan> plan;
  cdpr::Vec6<double> start_pose = cdpr::Vec6<double>::Zero();
  cdpr::CoordinateSplit controlled;
  cdpr::default_controlled_split(n, controlled);
  if (!to.empty() && from.empty()) {
    std::fprintf(stderr, "error: --to needs --from (the pose the platform is at)\n");
    return 2;
  }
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
  if (!to.empty()) {
    cdpr::MoveRequest req;
    req.from = start_pose;
    for (int k = 0; k < 6; ++k) req.to[k] = to[k];
    req.controlled = controlled;
    req.T = T;
    req.alpha = alpha;
    req.control_period = 1.0 / rate;
    req.hold_time = 1.0;
    plan = std::make_unique<cdpr::Plan>();
    cdpr::PlanReport report;
    cdpr::Status st = cdpr::plan_move(robot, req, *plan, report);
    auto check = std::make_unique<cdpr::SetpointGenerator>();
    cdpr::TensionPrediction prediction;
    PeakRate peak;
    peak.period = plan->control_period;
    if (st == cdpr::Status::kOk) st = check->start(robot, *plan, &prediction, &peak);
    if (st != cdpr::Status::kOk) {
      std::fprintf(stderr, "error: the move is refused before any motion: %s", cdpr::status_message(st));
      if (st == cdpr::Status::kSlackCable && prediction.worst_cable >= 0)
        std::fprintf(stderr, " (cable %s at t = %.3f s)", robot.cables[prediction.worst_cable].name, prediction.worst_time);
      std::fprintf(stderr, "\n");
      return 2;
    }
    for (int i = 0; i < n; ++i) {
      if (peak.peak[i] > max_speed) {
        std::fprintf(stderr, "error: the move is refused before any motion: cable %s would run at %.2f m/s, over the "
                     "winch limit of %.2f m/s (--max-cable-speed, or a longer --T)\n",
                     robot.cables[i].name, peak.peak[i], max_speed);
        return 2;
      }
    }
    log(0, "move planned: " + std::to_string(plan->motion.duration()) + " s, frequencies " +
               std::to_string(report.f_min) + "-" + std::to_string(report.f_max) + " Hz, shaper of " +
               std::to_string(plan->motion.shaper.count) + " impulses");
  }

  // The bus.
  cdpr::bus::MasterConfig config;
  config.drives = n;
  config.sync_period_us = static_cast<std::uint32_t>(1e6 / rate);
  config.packed = packed;
  {
    cdpr::bus::BusConfig bc{n, rate, bitrate, packed, 1000.0 / config.heartbeat_period_ms};
    cdpr::bus::BusLoad load;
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
  for (int i = 0; i < n; ++i) {
    config.drive[i].winch.params = robot.cables[i].winch;
    config.drive[i].winch.limits = cdpr::bus::WinchLimits{max_speed, max_accel};
  }
  cdpr::host::LoopbackBus loopback;
  std::unique_ptr<cdpr::host::CanPort> port;
  std::vector<std::unique_ptr<cdpr::host::CanPort>> drive_ports;
  std::vector<cdpr::host::VirtualDrive> drives;
  if (can_interface.empty()) {
    port = loopback.attach();
    cdpr::VecN<double> lengths;
    cdpr::inverse_kinematics(robot, start_pose, lengths);
    for (int i = 0; i < n; ++i) {
      cdpr::bus::WinchMap w{robot.cables[i].winch, {}};
      std::int32_t counts = 0;
      if (!from.empty()) w.to_counts(lengths[i], counts);
      cdpr::host::VirtualDriveConfig dc;
      dc.node = static_cast<std::uint8_t>(robot.cables[i].winch.node_id);
      dc.initial_counts = counts;
      drives.emplace_back(dc);
      drive_ports.push_back(loopback.attach());
    }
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
  auto master = std::make_unique<cdpr::bus::DriveMaster>();
  if (master->init(config) != cdpr::Status::kOk) {
    std::fprintf(stderr, "error: invalid drive configuration (node ids 1..127, distinct)\n");
    return 2;
  }
  master->start();

  if (!no_realtime) {
    sched_param sp{};
    sp.sched_priority = 80;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) log(0, "real time: SCHED_FIFO priority 80");
    else log(0, std::string("real time: SCHED_FIFO not permitted (") + std::strerror(errno) + "), running best effort");
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) log(0, "real time: memory locked");
    else log(0, std::string("real time: mlockall not permitted (") + std::strerror(errno) + ")");
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  auto generator = std::make_unique<cdpr::SetpointGenerator>();
  bool moving = false, moved = false, shutting_down = false;
  std::uint64_t move_cycles = 0;  // the trajectory clock: one setpoint step per control cycle
  const std::uint64_t period_ns = static_cast<std::uint64_t>(1e9 / rate);
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const std::uint64_t t0 = monotonic_us();
  cdpr::bus::MasterState last_state = master->state();
  std::vector<cdpr::bus::CanFrame> rx;
  cdpr::bus::FrameBuffer tx;
  std::uint64_t late = 0, cycles = 0;
  for (;;) {
    const std::uint64_t now = monotonic_us();
    const double t = (now - t0) * 1e-6;
    rx.clear();
    port->receive(rx);
    tx.clear();
    master->process(now, rx.data(), static_cast<int>(rx.size()), tx);
    for (int k = 0; k < tx.count; ++k) port->send(tx.frames[k]);
    for (size_t i = 0; i < drives.size(); ++i) {
      std::vector<cdpr::bus::CanFrame> in, out;
      drive_ports[i]->receive(in);
      drives[i].process(now, in, out);
      for (const auto& f : out) drive_ports[i]->send(f);
    }
    if (master->state() != last_state) {
      std::string msg = std::string("master: ") + cdpr::bus::master_state_name(last_state) + " -> " +
                        cdpr::bus::master_state_name(master->state());
      if (master->state() == cdpr::bus::MasterState::kFault) {
        const auto& f = master->fault();
        msg += std::string(" (") + cdpr::bus::fault_cause_name(f.cause) +
               (f.drive >= 0 ? std::string(", cable ") + robot.cables[f.drive].name : std::string(", whole bus")) +
               ", detail 0x" + [&] { char b[16]; std::snprintf(b, sizeof b, "%X", f.detail); return std::string(b); }() + ")";
        if (auto* sc = dynamic_cast<cdpr::host::SocketCanPort*>(port.get())) sc->discard_pending();
        moving = false;
      }
      log(t, msg);
      last_state = master->state();
    }
    if (master->state() == cdpr::bus::MasterState::kOperational && plan && !moving && !moved) {
      // Only move if the drives are where the plan starts.
      double worst = 0.0;
      for (int i = 0; i < n; ++i) {
        cdpr::VecN<double> l;
        cdpr::inverse_kinematics(robot, plan->start, l);
        worst = std::max(worst, std::abs(master->actual_length(i) - l[i]));
      }
      if (worst > 1e-3) {
        log(t, "move refused: the cables are " + std::to_string(worst * 1e3) + " mm from the plan's start lengths");
        moved = true;
      } else if (generator->start(robot, *plan) == cdpr::Status::kOk) {
        moving = true;
        move_cycles = 0;
        log(t, "move started");
      }
    }
    if (moving) {
      cdpr::Setpoint s;
      // A late cycle slows the move a little instead of doubling a winch step.
      const double tm = static_cast<double>(++move_cycles) / rate;
      const cdpr::Status gs = generator->update(tm, s);
      if (gs != cdpr::Status::kOk) {
        log(t, std::string("move aborted: the setpoint generator stopped: ") + cdpr::status_message(gs));
        moving = false;
        moved = true;
      } else if (master->set_target_lengths(s.lengths.data(), n) != cdpr::Status::kOk) {
        std::string detail;
        for (int i = 0; i < n; ++i) {
          const double step = s.lengths[i] - config.drive[i].winch.to_length(master->drive(i).target_counts);
          detail += std::string(" ") + robot.cables[i].name + ": " + std::to_string(step * 1e3) + " mm";
        }
        log(t, "move aborted: a setpoint step exceeds the winch limits (" + detail + " )");
        moving = false;
        moved = true;
      } else if (s.phase == cdpr::Phase::kHolding) {
        moving = false;
        moved = true;
        log(t, "move complete: holding at the goal lengths");
      }
    }
    ++cycles;
    if ((g_stop || (duration > 0 && t >= duration)) && !shutting_down) {
      shutting_down = true;
      log(t, g_stop ? "signal: disabling the drives" : "duration reached: disabling the drives");
      master->shutdown();
    } else if (shutting_down && master->state() == cdpr::bus::MasterState::kStopped) {
      // One more cycle delivers the last frames to the drives.
      static int drain = 0;
      if (++drain > 3) break;
    }
    // Absolute-time sleep to the next period.
    next.tv_nsec += static_cast<long>(period_ns);
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    timespec now_ts;
    clock_gettime(CLOCK_MONOTONIC, &now_ts);
    if (now_ts.tv_sec > next.tv_sec || (now_ts.tv_sec == next.tv_sec && now_ts.tv_nsec > next.tv_nsec)) ++late;
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  for (size_t i = 0; i < drives.size(); ++i)
    if (drives[i].state() != cdpr::bus::DriveState::kSwitchOnDisabled) {
      log(0, "warning: a simulated drive is still enabled");
      return 1;
    }
  std::printf("stopped cleanly after %llu cycles (%llu late); drives disabled\n", static_cast<unsigned long long>(cycles),
              static_cast<unsigned long long>(late));
  return 0;
}
