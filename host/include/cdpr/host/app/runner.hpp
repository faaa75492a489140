// The programs' loop, one implementation for winch-controller and cdpr-sim: every period the control
// loop's cycle (host/can/bus_cycle.hpp's one cycle, with the simulated drives or the plant behind the
// port), then outside the cycle the next goal, the events, and the way out: on SIGINT/SIGTERM, a
// SHUTDOWN command, the end of --duration (or, for the simulation, the goals done or a fault) a move in
// progress is stopped along its path (shaped), then the drives are disabled and the last frames
// delivered. Two clocks: a simulated one (lock-step, as fast as possible or paced to the wall clock)
// and the real-time one (absolute-time sleeps; a late cycle counted; after a stall of more than a
// period the missed periods are dropped instead of run back to back).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <time.h>

#include "cdpr/control/latency_histogram.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/host/control/control_loop.hpp"

namespace cdpr::host {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::uint64_t now_us() const = 0;  // this cycle's clock
  virtual double seconds() const = 0;        // since the start, for decisions and lines
  virtual void next() = 0;                   // to the next period
  virtual std::uint64_t late() const { return 0; }
  virtual std::uint64_t skipped() const { return 0; }
};

// Lock-step: cycle k at start_us + k periods; paced, each waits for its wall time.
class SimulatedClock final : public Clock {
 public:
  SimulatedClock(std::uint32_t period_us, std::uint64_t start_us, bool paced);
  std::uint64_t now_us() const override { return start_us_ + cycle_ * period_us_; }
  double seconds() const override { return static_cast<double>(cycle_ * period_us_) * 1e-6; }
  void next() override;

 private:
  std::uint64_t period_us_, start_us_, cycle_ = 0;
  bool paced_;
  timespec wall0_{};
};

// CLOCK_MONOTONIC with clock_nanosleep to absolute times; the control clock starts at 1 ms.
class RealTimeClock final : public Clock {
 public:
  explicit RealTimeClock(std::uint32_t period_us);
  std::uint64_t now_us() const override;
  double seconds() const override { return static_cast<double>(now_us()) * 1e-6; }
  void next() override;
  std::uint64_t late() const override { return late_; }
  std::uint64_t skipped() const override { return skipped_; }
  // Per cycle, as cyclictest: the wake-up latency (woken against the absolute target) and the step
  // time (woken to asleep again), in fixed histograms.
  const control::CycleLatency& latency() const { return latency_; }

 private:
  std::int64_t period_ns_;
  timespec next_{}, t0_{}, woke_{};
  bool woken_ = false;
  control::CycleLatency latency_;
  std::uint64_t late_ = 0, skipped_ = 0;
};

// The program's part in the loop (all optional).
class RunHooks {
 public:
  virtual ~RunHooks() = default;
  virtual void on_event(double t, const control::Event& e) {
    (void)t;
    (void)e;
  }
  virtual void after_process(double t) { (void)t; }
  // Whether the next goal may go now (the simulation: once the last one's window after arrival is over).
  virtual bool may_submit(double t) {
    (void)t;
    return true;
  }
  virtual void submitted(std::size_t k, double t) {
    (void)k;
    (void)t;
  }
};

// Where the loop's lines go ("signal: disabling the drives", ...). The loop runs in the control thread:
// a real-time program hands them to another thread (winch-controller: the telemetry's publisher,
// through its ring), never printing from the cycle. Null: printed at once (the simulation).
class LineSink {
 public:
  virtual ~LineSink() = default;
  virtual void line(double t, const char* text) = 0;  // no heap, no lock, no I/O
};

struct RunPolicy {
  double duration = 0.0;           // s (0: none)
  bool end_when_done = false;      // the given goals done (and may_submit again) end the run
  bool end_without_goals = false;  // no goals: nothing to wait for (the simulation without commands)
  bool stop_on_fault = false;      // a fault ends the run (the simulation)
  double bring_up_timeout = 0.0;   // s (0: none)
  bool log = false;                // a line for the way out ("signal: disabling the drives", ...)
  int shutdown_cycles = 4;         // cycles in the shutdown state before the end (the last frames delivered)
  LineSink* lines = nullptr;       // where the lines go (null: stdout at once)
  // Set (by the command listener) when a SHUTDOWN came while the drives were never brought up: the
  // run ends as a commanded shutdown.
  const std::atomic<bool>* shutdown_while_off = nullptr;
};

struct RunOutcome {
  Status cycle_status = Status::kOk;  // not kOk: a cycle failed (the plant left the workspace)
  double failed_at = 0.0;             // s, when it did
  bool bring_up_timed_out = false;
  bool trouble = false;             // a fault or a refusal at run time
  bool fault = false;               // the controller was in a fault at some time
  bool commanded_shutdown = false;  // a SHUTDOWN command ended the run
  const char* exit_cause = "";      // "signal", "duration reached", "shutdown command", ...
  std::uint64_t cycles = 0, late = 0, skipped = 0;
  std::uint64_t enabled_cycles = 0;  // cycles with any drive in operation enabled
  std::size_t submitted = 0;
  double wall_s = 0.0;
  std::int64_t peak_following[kMaxCables] = {};  // counts, per drive, while enabled
};

RunOutcome run_loop(ControlLoop& loop, Clock& clock, const std::vector<const control::CheckedMove*>& moves,
                    const RunPolicy& policy, RunHooks& hooks, const std::atomic<bool>& stop);

// SIGINT and SIGTERM set the returned flag.
const std::atomic<bool>& install_stop_signals();

// SCHED_FIFO priority 80 for the calling thread (the control thread) alone, pinned to `cpu` when
// >= 0, and mlockall, when permitted (a line each either way). Threads started afterwards inherit the
// policy: the program's other threads set SCHED_OTHER themselves (host/lcm's run_at_normal_priority).
void enter_real_time(int cpu = -1);

}  // namespace cdpr::host
