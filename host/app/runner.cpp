#include "cdpr/host/app/runner.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include "cdpr/host/app/run_setup.hpp"
#include "cdpr/host/app/memory_lock.hpp"

namespace cdpr::host {
namespace {

constexpr std::int64_t kNs = 1000000000LL;

void add_ns(timespec& ts, std::int64_t ns) {
  ts.tv_nsec += static_cast<long>(ns);
  while (ts.tv_nsec >= kNs) {
    ts.tv_nsec -= kNs;
    ++ts.tv_sec;
  }
}

std::int64_t ns_between(const timespec& from, const timespec& to) {
  return (static_cast<std::int64_t>(to.tv_sec) - from.tv_sec) * kNs + (to.tv_nsec - from.tv_nsec);
}

bool is_trouble(control::EventCode c) {
  using control::EventCode;
  return c == EventCode::kFault || c == EventCode::kMoveRefused || c == EventCode::kCommandRefused;
}

// The per-drive peak following error (counts), while enabled; whether any drive is enabled.
bool track_following(const control::WinchController& c, int n, std::int64_t* peak) {
  bool enabled = false;
  for (int i = 0; i < n; ++i) {
    const bus::DriveStatus& ds = c.master().drive(i);
    if (ds.state != bus::DriveState::kOperationEnabled) continue;
    enabled = true;
    const std::int64_t fe = static_cast<std::int64_t>(ds.target_counts) - ds.actual_counts;
    peak[i] = std::max(peak[i], fe < 0 ? -fe : fe);
  }
  return enabled;
}

void say(const RunPolicy& policy, double t, const char* text) {
  if (!policy.log) return;
  if (policy.lines)
    policy.lines->line(t, text);
  else
    log_line(t, text);
}

// "<cause>: <what>" into a fixed buffer (the control thread: no heap).
void say_because(const RunPolicy& policy, double t, const char* cause, const char* what) {
  char b[160];
  std::snprintf(b, sizeof b, "%s: %s", cause, what);
  say(policy, t, b);
}

// How the run ends (a stop along the path, then the drives disabled), decided after each period;
// decide() is true when the run is over.
struct ShutdownSequence {
  const RunPolicy& policy;
  bool exiting = false, shut = false;
  int drain = 0;

  bool decide(control::WinchController& ctl, double t, bool stop, bool done, RunOutcome& out) {
    using control::ControllerState;
    if (!shut && ctl.state() == ControllerState::kShutdown) {  // a SHUTDOWN command
      exiting = shut = out.commanded_shutdown = true;
      out.exit_cause = "shutdown command";
      say(policy, t, "shutdown command: the drives are disabled");
    }
    if (!exiting && ctl.state() == ControllerState::kOff && policy.shutdown_while_off &&
        policy.shutdown_while_off->load(std::memory_order_acquire)) {
      out.commanded_shutdown = true;
      out.exit_cause = "shutdown command";
      say(policy, t, "shutdown command: the drives were never enabled");
      return true;
    }
    const bool finished = policy.duration > 0 ? t >= policy.duration : done;
    const bool fault = policy.stop_on_fault && ctl.state() == ControllerState::kFault;
    if (!exiting && (stop || finished || fault)) {
      exiting = true;
      out.exit_cause = stop ? "signal" : finished ? (policy.duration > 0 ? "duration reached" : "goals done") : "fault";
      if (ctl.state() == ControllerState::kMoving) {
        say_because(policy, t, out.exit_cause, "stopping the move along its path first");
        if (ctl.stop_move() != Status::kOk) say(policy, t, "the stop was refused: disabling at once");
      }
    }
    if (exiting && !shut && ctl.state() != ControllerState::kMoving && ctl.state() != ControllerState::kStopping) {
      shut = true;
      if (ctl.state() == ControllerState::kOff) {
        say_because(policy, t, out.exit_cause, "the drives were never enabled");
        return true;
      }
      say_because(policy, t, out.exit_cause, "disabling the drives");
      if (ctl.shutdown() != Status::kOk) return true;  // never brought up
    }
    if (shut && ctl.state() == ControllerState::kShutdown && ++drain >= policy.shutdown_cycles) return true;
    if (policy.bring_up_timeout > 0 && ctl.state() == ControllerState::kBringUp && t > policy.bring_up_timeout) {
      out.bring_up_timed_out = out.trouble = true;
      return true;
    }
    return false;
  }
};

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

}  // namespace

SimulatedClock::SimulatedClock(std::uint32_t period_us, std::uint64_t start_us, bool paced)
    : period_us_(period_us), start_us_(start_us), paced_(paced) {
  clock_gettime(CLOCK_MONOTONIC, &wall0_);
}

void SimulatedClock::next() {
  ++cycle_;
  if (!paced_) return;
  timespec at = wall0_;
  add_ns(at, static_cast<std::int64_t>(cycle_ * period_us_) * 1000);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr);
}

RealTimeClock::RealTimeClock(std::uint32_t period_us) : period_ns_(static_cast<std::int64_t>(period_us) * 1000) {
  clock_gettime(CLOCK_MONOTONIC, &t0_);
  next_ = t0_;
}

std::uint64_t RealTimeClock::now_us() const {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ns_between(t0_, ts) / 1000) + 1000;
}

void RealTimeClock::next() {
  add_ns(next_, period_ns_);
  timespec now_ts;
  clock_gettime(CLOCK_MONOTONIC, &now_ts);
  if (woken_) latency_.step.add(ns_between(woke_, now_ts));
  const std::int64_t behind_ns = ns_between(next_, now_ts);
  if (behind_ns > 0) {
    ++late_;
    // More than a period behind (a stall): start again from now rather than catch up in a burst of
    // back-to-back cycles, whose SYNCs would come faster than the drives interpolate (each CSP drive
    // moves to a target over one period): the missed periods are dropped, the move runs that much
    // later (its clock is the step count).
    if (behind_ns > period_ns_) {
      skipped_ += static_cast<std::uint64_t>(behind_ns / period_ns_);
      next_ = now_ts;
    }
  }
  // A signal (SIGTERM) interrupts the sleep: sleep on to the target, never run a cycle early.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr) == EINTR) {
  }
  clock_gettime(CLOCK_MONOTONIC, &woke_);
  woken_ = true;
  // A late cycle did not sleep: its latency is how late it started.
  latency_.wake.add(ns_between(next_, woke_));
}

RunOutcome run_loop(ControlLoop& loop, Clock& clock, const std::vector<const control::CheckedMove*>& moves,
                    const RunPolicy& policy, RunHooks& hooks, const std::atomic<bool>& stop) {
  using control::ControllerState;
  RunOutcome out;
  control::WinchController& ctl = loop.controller();
  const int n = ctl.limits().n;
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t next = 0;
  ShutdownSequence way{policy};
  for (;; clock.next()) {
    const double t = clock.seconds();
    if (const Status st = loop.process(clock.now_us(), clock.late()); st != Status::kOk) {
      out.cycle_status = st;
      out.failed_at = t;
      out.trouble = true;
      break;
    }
    for (int k = 0; k < loop.event_count(); ++k) {
      if (is_trouble(loop.event(k).code)) out.trouble = true;
      hooks.on_event(t, loop.event(k));
    }
    if (track_following(ctl, n, out.peak_following)) ++out.enabled_cycles;
    if (ctl.state() == ControllerState::kFault) out.fault = true;
    ++out.cycles;
    hooks.after_process(t);
    if (policy.log && ctl.dropped_events() > 0 && out.cycles % 1000 == 0) {
      char b[80];
      std::snprintf(b, sizeof b, "%u events were dropped (queue full)", ctl.dropped_events());
      say(policy, t, b);
    }
    // Outside the cycle: the next goal, the way out.
    const bool idle = ctl.state() == ControllerState::kHolding && !ctl.move_pending();
    if (!way.exiting && idle && next < moves.size() && hooks.may_submit(t) && ctl.submit(*moves[next]) == Status::kOk)
      hooks.submitted(next++, t);
    // Done: every goal submitted and the last one over (holding, none pending: a goal submitted in
    // this period starts in the next).
    const bool done = policy.end_when_done && !moves.empty() && next == moves.size() &&
                      ctl.state() == ControllerState::kHolding && !ctl.move_pending() && hooks.may_submit(t);
    if (way.decide(ctl, t, stop, done || (policy.end_without_goals && moves.empty()), out)) break;
  }
  out.late = clock.late();
  out.skipped = clock.skipped();
  out.submitted = next;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

const std::atomic<bool>& install_stop_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return g_stop;
}

void enter_real_time(int cpu) {
  // This thread only (the control thread): the LCM, planner and publisher threads set themselves
  // to SCHED_OTHER when they start (run_at_normal_priority).
  sched_param sp{};
  sp.sched_priority = 80;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0)
    log_line(0, "real time: SCHED_FIFO priority 80 for the control thread alone");
  else
    log_line(0, std::string("real time: SCHED_FIFO not permitted (") + std::strerror(rc) + "), running best effort");
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    const int pin = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    log_line(0, pin == 0 ? "real time: the control thread pinned to CPU " + std::to_string(cpu)
                         : "real time: cannot pin the control thread to CPU " + std::to_string(cpu) + " (" +
                               std::strerror(pin) + ")");
  }
  if (lock_current_memory() == 0)
    log_line(0, "real time: memory locked (what exists now: not LCM's later buffers)");
  else
    log_line(0, std::string("real time: mlockall not permitted (") + std::strerror(errno) + ")");
}

}  // namespace cdpr::host
