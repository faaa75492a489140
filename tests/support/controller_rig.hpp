// The whole simulated cycle under a fake clock: control::WinchController on the loopback bus with one
// simulated CiA 402 drive per cable (host::DriveSimulator), 1 ms per cycle. The cycle is the programs'
// own (host::run_bus_cycle); the rig only records the frames and events of every cycle. Plans and
// checks moves as a program would (outside the cycle).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "cdpr/host/can/bus_cycle.hpp"
#include "cdpr/host/can/can_port.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"
#include "test_support.hpp"

namespace cdpr::test {

struct ControllerRig {
  Robot robot;
  host::LoopbackBus loopback;  // before the ports attached to it
  std::unique_ptr<host::CanPort> port;
  host::DriveSimulator drives;
  control::ControllerConfig config;
  std::unique_ptr<control::WinchController> controller = std::make_unique<control::WinchController>();
  bus::FrameBuffer rx, tx;  // the last cycle's
  std::vector<control::Event> events;
  std::uint64_t now = 1000;
  long cycles = 0;
  bool drives_alive = true, controller_alive = true;

  // Drives at the lengths of `pose` (a static equilibrium of the controlled coordinates there).
  void build(const std::string& name, const Vec6<double>& pose, double max_speed = 1.5, double max_accel = 10.0,
             double rate_hz = 1000.0) {
    robot = load_robot(name);
    config = control::make_controller_config(robot, rate_hz, bus::WinchLimits{max_speed, max_accel});
    ASSERT_EQ(controller->init(robot, config), Status::kOk);
    EquilibriumAnalysis eq;
    ASSERT_EQ(analyse_at_controlled(robot, controlled(robot.n), pose, AnalysisOptions{}, eq), Status::kOk);
    start_pose = eq.pose;
    port = loopback.attach();
    const host::Error e = drives.init(
        robot, eq.lengths, [this]() -> host::Result<std::unique_ptr<host::CanPort>> { return loopback.attach(); });
    ASSERT_FALSE(e) << e.message;
    ASSERT_EQ(controller->start(), Status::kOk);
  }
  // One cycle as the programs run it; a dead controller (controller_alive false) neither steps nor sends,
  // and dead drives do not process.
  void process() {
    const auto behind = [this](std::uint64_t t) {
      if (drives_alive) drives.process(t);
    };
    if (controller_alive) {
      EXPECT_EQ(host::run_bus_cycle(*controller, *port, now, rx, tx, behind), Status::kOk);
    } else {
      rx.clear();
      port->receive(rx);
      tx.clear();
      behind(now);
    }
    control::Event e;
    while (controller->pop_event(e)) events.push_back(e);
    now += config.master.sync_period_us;
    ++cycles;
  }
  bool run_until(control::ControllerState s, int max_cycles) {
    for (int k = 0; k < max_cycles && controller->state() != s; ++k) process();
    return controller->state() == s;
  }
  // Submits a checked move and runs until the controller holds again (the move done or refused).
  bool run_move(const control::CheckedMove& move, int max_cycles = 20000) {
    if (controller->submit(move) != Status::kOk) return false;
    for (int k = 0;
         k < max_cycles && (controller->move_pending() || controller->state() != control::ControllerState::kHolding);
         ++k)
      process();
    return controller->state() == control::ControllerState::kHolding && !controller->move_pending();
  }
  int count(control::EventCode code) const {
    int c = 0;
    for (const auto& e : events) c += e.code == code;
    return c;
  }
  const control::Event* last(control::EventCode code) const {
    for (auto it = events.rbegin(); it != events.rend(); ++it)
      if (it->code == code) return &*it;
    return nullptr;
  }
  // The frames of the last cycle that quick-stopped every drive (controlword 0x0002).
  bool quick_stopped_all() const {
    int seen = 0;
    for (int k = 0; k < tx.count; ++k) {
      const auto& f = tx.frames[k];
      if (f.id() > bus::kRpdo2Base && f.id() <= bus::kRpdo2Base + 127 && f.len == 2 && f.data[0] == 0x02) ++seen;
    }
    return seen == robot.n;
  }

  // Where the platform hangs now: the equilibrium at the commanded lengths (guess: the last pose).
  Vec6<double> pose_now() const {
    EquilibriumAnalysis eq;
    const Vec6<double> guess = controller->setpoint().pose.norm() > 0 ? controller->setpoint().pose : start_pose;
    if (analyse_at_lengths(robot, controller->commanded_lengths(), guess, AnalysisOptions{}, eq) != Status::kOk)
      return guess;
    return eq.pose;
  }
  MoveRequest request(const Vec6<double>& from, const Vec6<double>& to, LawKind kind = LawKind::kShaped) const {
    MoveRequest r;
    r.from = from;
    r.to = to;
    r.controlled = controlled(robot.n);
    r.kind = kind;
    r.control_period = config.master.sync_period_us * 1e-6;
    r.hold_time = 0.5;
    return r;
  }
  // Plans and checks a move; the CheckedMove's report says how it went.
  Status check(const MoveRequest& r, control::CheckedMove& move, Plan* plan_out = nullptr) const {
    Plan plan;
    PlanReport report;
    const Status st = plan_move(robot, r, plan, report);
    if (plan_out) *plan_out = plan;
    if (st != Status::kOk) return st;
    return control::check_move(robot, controller->limits(), plan, move);
  }

  Vec6<double> start_pose = Vec6<double>::Zero();
};

}  // namespace cdpr::test
