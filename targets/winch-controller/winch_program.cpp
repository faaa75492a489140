#include "winch_program.hpp"

#include <cmath>
#include <cstdio>

#include "cdpr/bus/bus_load.hpp"
#include "cdpr/host/app/hardware_loop.hpp"
#include "cdpr/host/app/lcm_session.hpp"
#include "cdpr/host/app/run_setup.hpp"
#include "cdpr/host/app/runner.hpp"

namespace cdpr::host {
namespace {

int fail(const Error& e, int code) {
  std::fprintf(stderr, "error: %s\n", e.message.c_str());
  return code;
}

// The cyclic load on the bus against the budget (refused with the rate that fits, or packing).
Error check_bus(const WinchOptions& w, const Robot& robot, double rate, control::ControllerConfig& config,
                double& load_out) {
  const int n = robot.n;
  config.master.packed = w.packed;
  bus::BusConfig bc{n,
                    rate,
                    w.bitrate,
                    w.packed,
                    1000.0 / config.master.heartbeat_period_ms,
                    1000.0 / config.master.master_heartbeat_ms};
  bus::BusLoad load;
  if (bus::check_bus_load(bc, load, w.budget) != Status::kOk) {
    bc.packed = true;
    const bus::BusLoad with_packing = bus::bus_load(bc, w.budget);
    char b[256];
    std::snprintf(b, sizeof b,
                  "%d drives at %.0f Hz load the %.0f kbit/s bus to %.1f%% (budget %.0f%%); %.0f Hz would fit", n, rate,
                  w.bitrate / 1e3, 100 * load.load, 100 * w.budget, load.max_rate_hz);
    std::string why = b;
    if (!w.packed && with_packing.load <= w.budget)
      why += ", or --packed (" + std::to_string(static_cast<int>(100 * with_packing.load)) + "%)";
    return make_error(Status::kBusOverload, why);
  }
  load_out = load.load;
  log_line(0, "bus load " + std::to_string(static_cast<int>(1000 * load.load) / 10.0).substr(0, 4) + "% of " +
                  std::to_string(static_cast<int>(w.bitrate / 1000)) + " kbit/s" + (w.packed ? " (packed)" : ""));
  return Error::ok();
}

// Per drive: where it ended, and how closely it followed; then the run.
void summarise(const RunSetup& s, control::WinchController& ctl, const RunOutcome& r, LcmSession& lcm) {
  const Robot& robot = s.robot();
  for (int i = 0; i < robot.n; ++i) {
    const bus::DriveStatus& ds = ctl.master().drive(i);
    const double per_count = 1.0 / std::fabs(robot.cables[i].winch.counts_per_metre());
    std::printf(
        "drive %d (cable %s, node %d): final length %.4f m (%d counts), peak following error %.3f mm (%lld "
        "counts); last move peak %.3f m/s, %.3f m/s^2\n",
        i + 1, robot.cables[i].name, robot.cables[i].winch.node_id, ctl.master().actual_length(i), ds.actual_counts,
        r.peak_following[i] * per_count * 1e3, static_cast<long long>(r.peak_following[i]), ctl.peaks().rate[i],
        ctl.peaks().accel[i]);
  }
  std::printf(
      "stopped %s after %llu cycles (%llu late, %llu periods dropped after stalls); %u moves completed (%zu given, "
      "%llu by command); drives disabled; %llu messages published, %llu dropped\n",
      r.trouble ? "after a fault or a refusal" : "cleanly", static_cast<unsigned long long>(r.cycles),
      static_cast<unsigned long long>(r.late), static_cast<unsigned long long>(r.skipped), ctl.moves_completed(),
      s.moves.size(), static_cast<unsigned long long>(lcm.commands_submitted()),
      static_cast<unsigned long long>(lcm.telemetry().published()),
      static_cast<unsigned long long>(lcm.telemetry().dropped()));
}

}  // namespace

int run_winch_controller(const ProgramOptions& o, const WinchOptions& w) {
  double bus_load = 0.0;
  RunRequest request;
  request.real_drives = !o.can_interface.empty();
  request.log_plans = true;
  request.configure = [&](const Robot& robot, control::ControllerConfig& config) {
    return check_bus(w, robot, o.rate, config, bus_load);
  };
  auto setup = prepare_run(o, request);
  if (!setup) return fail(setup.error(), 2);
  const RunSetup& s = **setup;
  log_line(0, "control period " + std::to_string(s.config.master.sync_period_us) + " us");
  HardwareLoop loop;
  if (Error e = loop.init(s.robot(), s.config, o.can_interface, s.start_lengths, o.drives)) return fail(e, 2);
  log_line(0, loop.simulated()
                  ? "bus: in-process loopback with " + std::to_string(s.robot().n) + " simulated CiA 402 drives"
                  : "bus: SocketCAN " + o.can_interface);
  if (!w.no_realtime) enter_real_time();
  // Telemetry and commands: threads of their own, fed from the cycle without locks or heap.
  LcmSession lcm;
  TelemetryConfig tc;
  tc.bus_load = bus_load;
  if (Error e = lcm.start(s, o.lcm, o.quiet, tc)) return fail(e, 2);
  if (lcm.commands())
    log_line(0, "LCM: " + o.lcm.url + ", channels " + o.lcm.prefix + "* (commands on " + o.lcm.prefix + "COMMAND)");
  loop.set_observer(lcm.observer());
  const std::atomic<bool>& stop = install_stop_signals();
  if (const Status st = loop.controller().start(); st != Status::kOk)
    return fail(make_error(st, std::string("the controller did not start: ") + status_message(st)), 1);
  RealTimeClock clock(s.config.master.sync_period_us);
  RunPolicy policy;
  policy.duration = o.duration;
  policy.log = true;
  RunHooks hooks;
  const RunOutcome r = run_loop(loop, clock, s.checked_moves(), policy, hooks, stop);
  lcm.stop();
  for (int i = 0; i < loop.drives().count(); ++i)
    if (loop.drives().drive(i).state() != bus::DriveState::kSwitchOnDisabled) {
      log_line(0, "warning: a simulated drive is still enabled");
      return 1;
    }
  summarise(s, loop.controller(), r, lcm);
  return r.trouble ? 1 : 0;
}

}  // namespace cdpr::host
