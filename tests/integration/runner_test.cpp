// The programs' loop (host/app/runner: run_loop, ShutdownSequence, the clocks) tested directly, not
// only through the spawned programs: a fake ControlLoop around the controller rig (the controller on
// the loopback bus with simulated drives; the loop can be told to fail a period, or to leave the
// drives silent), a simulated clock, scripted hooks and stop flags. Each way out of the loop: the
// goals done, the duration reached, a stop signal during a move (stopped along the path, then the
// drives disabled), a SHUTDOWN command, a failed period, a bring-up that never completes.
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "cdpr/host/app/runner.hpp"
#include "cdpr/host/can/bus_cycle.hpp"
#include "controller_rig.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using control::ControllerState;
using control::EventCode;

// A ControlLoop as the programs' loops are (the one bus cycle, the drives behind the port, the
// period's events collected once), with two faults it can be told to play: a period that fails
// (as the simulation's plant leaving the workspace) and drives that never answer.
class FakeLoop final : public host::ControlLoop {
 public:
  explicit FakeLoop(test::ControllerRig& rig) : rig_(rig) {}
  long fail_at_period = -1;
  bool drives_silent = false;
  long periods = 0;

  Status process(std::uint64_t now_us, std::uint64_t) override {
    if (periods == fail_at_period) return Status::kOutOfRange;
    const Status st =
        host::run_bus_cycle(*rig_.controller, *rig_.port, now_us, rig_.rx, rig_.tx, [this](std::uint64_t t) {
          if (!drives_silent) rig_.drives.process(t);
        });
    events_.collect(*rig_.controller);
    for (int k = 0; k < events_.count(); ++k) seen.push_back(events_[k].code);
    ++periods;
    return st;
  }
  control::WinchController& controller() override { return *rig_.controller; }
  int event_count() const override { return events_.count(); }
  const control::Event& event(int k) const override { return events_[k]; }
  void set_observer(host::CycleObserver*) override {}
  std::vector<EventCode> seen;
  bool saw(EventCode c) const {
    for (EventCode s : seen)
      if (s == c) return true;
    return false;
  }

 private:
  test::ControllerRig& rig_;
  host::PeriodEvents events_;
};

// Scripted hooks: the events the loop hands out, and an action at a time.
struct Script final : public host::RunHooks {
  std::vector<EventCode> events;
  std::vector<double> submitted_at;
  std::function<void(double)> at;
  void on_event(double, const control::Event& e) override { events.push_back(e.code); }
  void after_process(double t) override {
    if (at) at(t);
  }
  void submitted(std::size_t, double t) override { submitted_at.push_back(t); }
};

const Vec6<double> kA = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kB = test::pose(1.0, -0.3, -0.37, 0.0, 0.0, 0.05);

struct Bench {
  test::ControllerRig rig;
  control::CheckedMove move;
  Bench() {
    rig.build("unibo-4cable", kA);
    EXPECT_TRUE(rig.run_until(ControllerState::kHolding, 3000));
    EXPECT_EQ(rig.check(rig.request(rig.start_pose, kB), move), Status::kOk);
  }
};

host::RunPolicy simulation_policy() {
  host::RunPolicy p;
  p.end_when_done = true;
  p.stop_on_fault = true;
  return p;
}

TEST(Runner, EndsWhenTheGoalsAreDoneWithTheDrivesDisabled) {
  Bench b;
  FakeLoop loop(b.rig);
  host::SimulatedClock clock(1000, b.rig.now, false);
  Script hooks;
  std::atomic<bool> stop{false};
  const host::RunOutcome out = host::run_loop(loop, clock, {&b.move}, simulation_policy(), hooks, stop);
  EXPECT_EQ(out.cycle_status, Status::kOk);
  EXPECT_FALSE(out.trouble);
  EXPECT_EQ(out.submitted, 1u);
  ASSERT_EQ(hooks.submitted_at.size(), 1u);
  EXPECT_STREQ(out.exit_cause, "goals done");
  EXPECT_TRUE(loop.saw(EventCode::kMoveCompleted));
  EXPECT_EQ(b.rig.controller->state(), ControllerState::kShutdown);  // disabled before the end
  // The whole move ran: its duration, the hold, then the shutdown's cycles.
  EXPECT_GT(static_cast<double>(out.cycles) * 1e-3, b.move.plan().motion.duration());
  EXPECT_EQ(out.cycles, static_cast<std::uint64_t>(loop.periods));
}

TEST(Runner, AStopSignalDuringAMoveStopsItAlongItsPathThenDisables) {
  Bench b;
  FakeLoop loop(b.rig);
  host::SimulatedClock clock(1000, b.rig.now, false);
  Script hooks;
  std::atomic<bool> stop{false};
  double stopped_at = -1.0;
  hooks.at = [&](double t) {
    if (stopped_at < 0 && b.rig.controller->state() == ControllerState::kMoving && t > 0.3) {
      stop = true;
      stopped_at = t;
    }
  };
  const host::RunOutcome out = host::run_loop(loop, clock, {&b.move}, simulation_policy(), hooks, stop);
  ASSERT_GT(stopped_at, 0.0);
  EXPECT_STREQ(out.exit_cause, "signal");
  EXPECT_FALSE(out.commanded_shutdown);
  EXPECT_TRUE(loop.saw(EventCode::kStopStarted)) << "stopped along the path, not cut";
  EXPECT_FALSE(loop.saw(EventCode::kFault));
  EXPECT_EQ(b.rig.controller->state(), ControllerState::kShutdown);
  // A shaped stop takes its own time, then the shutdown's few cycles: no cut at the signal.
  EXPECT_GT(static_cast<double>(out.cycles) * 1e-3, stopped_at + 0.05);
}

TEST(Runner, TheDurationEndsTheRun) {
  Bench b;
  FakeLoop loop(b.rig);
  host::SimulatedClock clock(1000, b.rig.now, false);
  Script hooks;
  std::atomic<bool> stop{false};
  host::RunPolicy p;
  p.duration = 0.25;
  const host::RunOutcome out = host::run_loop(loop, clock, {}, p, hooks, stop);
  EXPECT_STREQ(out.exit_cause, "duration reached");
  EXPECT_NEAR(static_cast<double>(out.cycles) * 1e-3, 0.25, 0.01);
  EXPECT_EQ(b.rig.controller->state(), ControllerState::kShutdown);
}

TEST(Runner, AShutdownCommandEndsItAsCommanded) {
  Bench b;
  FakeLoop loop(b.rig);
  host::SimulatedClock clock(1000, b.rig.now, false);
  Script hooks;
  std::atomic<bool> stop{false};
  hooks.at = [&](double t) {
    if (t > 0.05 && b.rig.controller->state() == ControllerState::kHolding) b.rig.controller->shutdown();
  };
  host::RunPolicy p;
  p.duration = 5.0;
  const host::RunOutcome out = host::run_loop(loop, clock, {}, p, hooks, stop);
  EXPECT_TRUE(out.commanded_shutdown);
  EXPECT_STREQ(out.exit_cause, "shutdown command");
  EXPECT_LT(static_cast<double>(out.cycles) * 1e-3, 1.0);
}

TEST(Runner, AFailedPeriodEndsTheRunAndSaysWhen) {
  Bench b;
  FakeLoop loop(b.rig);
  loop.fail_at_period = 120;
  host::SimulatedClock clock(1000, b.rig.now, false);
  Script hooks;
  std::atomic<bool> stop{false};
  const host::RunOutcome out = host::run_loop(loop, clock, {&b.move}, simulation_policy(), hooks, stop);
  EXPECT_EQ(out.cycle_status, Status::kOutOfRange);
  EXPECT_TRUE(out.trouble);
  EXPECT_NEAR(out.failed_at, 0.120, 1e-9);
  EXPECT_EQ(out.cycles, 120u);
}

TEST(Runner, ABringUpThatNeverCompletesTimesOut) {
  test::ControllerRig rig;
  rig.build("unibo-4cable", kA);  // started, not yet up: the drives have not answered
  FakeLoop loop(rig);
  loop.drives_silent = true;
  host::SimulatedClock clock(1000, rig.now, false);
  Script hooks;
  std::atomic<bool> stop{false};
  host::RunPolicy p;
  p.bring_up_timeout = 0.4;
  const host::RunOutcome out = host::run_loop(loop, clock, {}, p, hooks, stop);
  EXPECT_TRUE(out.bring_up_timed_out);
  EXPECT_TRUE(out.trouble);
  EXPECT_NEAR(static_cast<double>(out.cycles) * 1e-3, 0.4, 0.01);
  EXPECT_EQ(out.enabled_cycles, 0u);  // nothing moved
}

}  // namespace
}  // namespace cdpr
