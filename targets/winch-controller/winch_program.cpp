#include "winch_program.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "cdpr/bus/bus_load.hpp"
#include "cdpr/host/app/bus_loop.hpp"
#include "cdpr/host/app/lcm_session.hpp"
#include "cdpr/host/app/run_setup.hpp"
#include "cdpr/host/app/runner.hpp"
#include "cdpr/host/exit_code.hpp"
#ifdef CDPR_WITH_CALIBRATION
#include "cdpr/host/calibration/calibration_run.hpp"
#endif

namespace cdpr::host {
namespace {

// The exit status (host/exit_code.hpp), for systemd (the unit: RestartPreventExitStatus=2,
// Restart=on-failure): `e` met while starting or while running.
int exit_with(const Error& e, When when) {
  std::fprintf(stderr, "error: %s\n", e.message.c_str());
  const ExitCode code = exit_code_of(e.status, when);
  std::fprintf(stderr, "exit %d: %s%s\n", exit_status(code), exit_code_meaning(code),
               code == ExitCode::kRefused ? " (a restart leaves the drives disabled until ENABLE)" : "");
  return exit_status(code);
}

// 0 a commanded shutdown (whatever was refused before) or a clean end; 1 a fault (an operator's quick
// stop included) or a refusal at run time.
int exit_code(const RunOutcome& r) {
  const ExitCode code = r.commanded_shutdown && r.cycle_status == Status::kOk ? ExitCode::kDone
                        : r.trouble || r.fault                                ? ExitCode::kRefused
                                                                              : ExitCode::kDone;
  std::fprintf(stderr, "exit %d: %s%s\n", exit_status(code),
               r.commanded_shutdown         ? "shutdown command"
               : code == ExitCode::kRefused ? "after a fault or a refusal at run time"
                                            : r.exit_cause,
               code == ExitCode::kRefused ? " (a restart leaves the drives disabled until ENABLE)" : "");
  return exit_status(code);
}

// Transient causes (kUnavailable: the CAN interface or the network not up yet) are retried here
// with a doubling wait (0.5 s .. 4 s, 7.5 s in all), each said; then the program exits 3.
template <class Attempt>
Error with_retries(Attempt attempt) {
  double wait_s = 0.5;
  constexpr int kAttempts = 5;
  for (int k = 1;; ++k) {
    Error e = attempt();
    if (!e || e.status != Status::kUnavailable || k == kAttempts) return e;
    char b[96];
    std::snprintf(b, sizeof b, "; attempt %d of %d, the next in %.1f s", k, kAttempts, wait_s);
    log_line(0, "transient: " + e.message + b);
    std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
    wait_s *= 2;
  }
}

// The drives are enabled by --enable-on-start or an authenticated ENABLE: refuse a run where
// neither can happen (it would hold the drives disabled forever).
Error check_enable_path(const ProgramOptions& o, const WinchOptions& w) {
  if (w.enable_on_start) return Error::ok();
  if (o.lcm.no_lcm)
    return make_error(
        Status::kInvalidArgument,
        "--no-lcm: no ENABLE command can come, so the drives would never be enabled: add --enable-on-start");
  if (o.lcm.command_keys.empty() && o.lcm.operators_path.empty() && !o.lcm.insecure_commands)
    return make_error(Status::kInvalidArgument,
                      "no --command-key: no ENABLE command can be taken, so the drives would never be enabled: add "
                      "--command-key FILE or --enable-on-start");
  return Error::ok();
}

// The runner's lines through the telemetry's ring: the publisher thread prints them.
class TelemetryLines final : public LineSink {
 public:
  explicit TelemetryLines(Telemetry& t) : telemetry_(t) {}
  void line(double t, const char* text) override { telemetry_.push_line(static_cast<std::uint64_t>(t * 1e6), text); }

 private:
  Telemetry& telemetry_;
};

// The cyclic load on the bus against the budget. A refusal names both remedies with their numbers: the
// rate that fits as configured, and --packed (its load at this rate, and the rate that fits with it:
// at 1 kHz on 4 drives packing gives 71.2 %, just over 70 %, and was not named at all).
Error check_bus(const WinchOptions& w, const Robot& robot, double rate, control::ControllerConfig& config,
                double& load_out) {
  const int n = robot.n;
  config.master.packed = w.packed;
  bus::BusConfig bc{n,
                    rate,
                    w.bitrate,
                    w.packed,
                    1000.0 / config.master.heartbeat_period_ms,
                    1000.0 / config.master.master_heartbeat_ms,
                    config.master.torque};
  bus::BusLoad load;
  if (bus::check_bus_load(bc, load, w.budget) != Status::kOk) {
    bc.packed = true;
    const bus::BusLoad with_packing = bus::bus_load(bc, w.budget);
    // Rounded down: the printed rate itself fits.
    char b[320];
    int used = std::snprintf(
        b, sizeof b, "%d drives at %.0f Hz load the %.0f kbit/s bus to %.1f%% (budget %.0f%%)%s; %.0f Hz would fit", n,
        rate, w.bitrate / 1e3, 100 * load.load, 100 * w.budget, w.packed ? " with --packed" : "",
        std::floor(load.max_rate_hz));
    if (!w.packed && used > 0 && used < static_cast<int>(sizeof b)) {
      if (with_packing.load <= w.budget)
        std::snprintf(b + used, sizeof b - used, ", or --packed (%.1f%% at %.0f Hz)", 100 * with_packing.load, rate);
      else
        std::snprintf(b + used, sizeof b - used, "; --packed loads it to %.1f%% at %.0f Hz and fits up to %.0f Hz",
                      100 * with_packing.load, rate, std::floor(with_packing.max_rate_hz));
    }
    return make_error(Status::kBusOverload, b);
  }
  load_out = load.load;
  char b[96];
  std::snprintf(b, sizeof b, "bus load %.1f%% of %.0f kbit/s%s", 100 * load.load, w.bitrate / 1e3,
                w.packed ? " (packed)" : "");
  log_line(0, b);
  return Error::ok();
}

// The cycle's latency record, as cyclictest prints it.
void print_latency(const control::CycleLatency& l) {
  const auto line = [](const char* what, const control::LatencySummary& s) {
    std::printf("%s (us, %llu cycles): min %.1f, mean %.1f, p99 %.0f, p99.9 %.0f, max %.1f%s\n", what,
                static_cast<unsigned long long>(s.count), s.min_us, s.mean_us, s.p99_us, s.p999_us, s.max_us,
                s.overflow ? " (some beyond the 10 ms histogram)" : "");
  };
  line("cycle latency, wake-up", l.wake.summary());
  line("cycle latency, step time", l.step.summary());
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
    if (s.config.master.torque)
      std::printf("drive %d (cable %s): torque actual %d per mille of its rated torque (last TPDO)\n", i + 1,
                  robot.cables[i].name, ds.torque_permille);
  }
  std::printf(
      "stopped %s after %llu cycles (%llu late, %llu periods dropped after stalls; drives enabled during %llu); %u "
      "moves completed (%zu given, %llu by command); drives disabled; %llu messages published, %llu dropped\n",
      r.commanded_shutdown ? "by a shutdown command"
      : r.trouble          ? "after a fault or a refusal"
                           : "cleanly",
      static_cast<unsigned long long>(r.cycles), static_cast<unsigned long long>(r.late),
      static_cast<unsigned long long>(r.skipped), static_cast<unsigned long long>(r.enabled_cycles),
      ctl.moves_completed(), s.moves.size(), static_cast<unsigned long long>(lcm.commands_submitted()),
      static_cast<unsigned long long>(lcm.telemetry().published()),
      static_cast<unsigned long long>(lcm.telemetry().dropped()));
}

}  // namespace

int run_winch_controller(const ProgramOptions& options, const WinchOptions& w) {
  ProgramOptions o = options;
  double bus_load = 0.0;
  RunRequest request;
#ifdef CDPR_WITH_CALIBRATION
  CalibrationRun calibration;
  if (o.calibration.enabled) {
    if (Error e = calibration.configure(o.calibration, o.robot_file)) return exit_with(e, When::kStarting);
    o.torque = true;  // the drives measure: their torque in TPDO1 (the bus-load check counts it)
    request.goals = [&](const RunSetup& s, std::vector<GoalSpec>& goals) {
      return calibration.goals(s, request, goals);
    };
  }
#endif
  request.real_drives = !o.can_interface.empty();
  request.log_plans = true;
  request.configure = [&](const Robot& robot, control::ControllerConfig& config) {
    return check_bus(w, robot, o.rate, config, bus_load);
  };
  auto setup = prepare_run(o, request);
  if (!setup) return exit_with(setup.error(), When::kStarting);
  const RunSetup& s = **setup;
  if (Error e = check_enable_path(o, w)) return exit_with(e, When::kStarting);
  log_line(0, "control period " + std::to_string(s.config.master.sync_period_us) + " us");
  BusLoop loop;
  if (Error e = with_retries([&] {
        return loop.init(s.robot(), s.config, o.can_interface, s.start_lengths, simulated_drive_settings(o));
      }))
    return exit_with(e, When::kStarting);
  log_line(0, loop.simulated()
                  ? "bus: in-process loopback with " + std::to_string(s.robot().n) + " simulated CiA 402 drives"
                  : "bus: SocketCAN " + o.can_interface);
  // Telemetry and commands: threads of their own at normal priority, fed from the cycle without
  // locks or heap; then the control thread (this one) alone becomes real time.
  LcmSession lcm;
  TelemetryConfig tc;
  tc.bus_load = bus_load;
  if (Error e = with_retries([&] { return lcm.start(s, o.lcm, o.quiet, tc); })) return exit_with(e, When::kStarting);
  if (lcm.commands())
    log_line(0, "LCM: " + o.lcm.url + ", channels " + o.lcm.prefix + "* (commands on " + o.lcm.prefix + "COMMAND)");
  if (!w.no_realtime) enter_real_time(w.cpu);
  loop.set_observer(lcm.observer());
  const std::atomic<bool>& stop = install_stop_signals();
  if (w.enable_on_start) {
    log_line(0, "drives: enabling them now (--enable-on-start)");
    if (const Status st = loop.controller().start(); st != Status::kOk)
      return exit_with(make_error(st, std::string("the controller did not start: ") + status_message(st)),
                       When::kRunning);
  } else {
    log_line(0,
             "drives: disabled until an authenticated ENABLE command (cdpr-command --key FILE --controller ID.pub "
             "enable); a restart "
             "never enables them");
  }
  RealTimeClock clock(s.config.master.sync_period_us);
  lcm.telemetry().set_cycle_latency(&clock.latency());
  TelemetryLines lines(lcm.telemetry());
  RunPolicy policy;
  policy.duration = o.duration;
  policy.log = true;
  policy.lines = &lines;
  policy.shutdown_while_off = lcm.shutdown_while_off();
  policy.end_when_done = o.calibration.enabled;  // a calibration ends after its last record
  RunHooks plain;
  RunHooks* hooks = &plain;
#ifdef CDPR_WITH_CALIBRATION
  if (o.calibration.enabled) hooks = &calibration.start(s, loop.controller(), &lines);
#endif
  const RunOutcome r = run_loop(loop, clock, s.checked_moves(), policy, *hooks, stop);
  lcm.stop();
  for (int i = 0; i < loop.drives().count(); ++i)
    if (loop.drives().drive(i).state() != bus::DriveState::kSwitchOnDisabled &&
        loop.drives().drive(i).state() != bus::DriveState::kNotReadyToSwitchOn) {
      log_line(0, "warning: a simulated drive is still enabled");
      return exit_status(ExitCode::kRefused);
    }
  summarise(s, loop.controller(), r, lcm);
  print_latency(clock.latency());
#ifdef CDPR_WITH_CALIBRATION
  // After the drives are disabled, outside the control loop: the estimation and the identification.
  if (o.calibration.enabled && !r.trouble) {
    nlohmann::json report;
    if (Error e = calibration.finish(s, report)) return exit_with(e, When::kRunning);
  }
#endif
  // A log or CSV not written whole (a full disk, EIO) is a failed run, whatever the robot did.
  if (Error e = lcm.telemetry().output_error()) return exit_with(e, When::kRunning);
  return exit_code(r);
}

}  // namespace cdpr::host
