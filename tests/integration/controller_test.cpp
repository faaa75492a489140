// control::WinchController under a fake clock on the loopback bus with simulated drives, for the
// 4-, 3- and 2-cable robots: moves accepted and completed, refusals before motion (slack, speed,
// acceleration, wrong start lengths) each with its own status and event, a drive fault mid-move,
// reset, stop, shutdown, a sequence, the drives stopping when the controller dies; and seeded
// random moves over the three workspaces, streamed through the controller.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "cdpr/host/control/event_text.hpp"
#include "controller_rig.hpp"

namespace cdpr {
namespace {

using control::ControllerState;
using control::EventCode;

struct Robot3 {
  const char* name;
  Vec6<double> from, to;
};

// A move inside each prototype's static workspace (the 4-cable one is the paper's Section VI).
const Robot3 kRobots[] = {
    {"unibo-4cable", test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12),
     test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0)},
    {"unibo-3cable", test::pose(1.07, -0.85, -0.40, 0, 0, 0), test::pose(1.22, -0.70, -0.32, 0, 0, 0)},
    {"unibo-2cable", test::pose(0.83, -0.54, -0.67, 0, 0, 0), test::pose(1.03, -0.54, -0.55, 0, 0, 0)},
};

// ---- one configuration, one period ---------------------------------------------------------------

// Every program takes its period from control_period_us: 1e6 / rate rounded (cdpr-sim used to round,
// winch-controller to truncate: 1667 us against 1666 us at 600 Hz).
TEST(ControllerConfig, ThePeriodOfARateIsRoundedToTheNearestMicrosecond) {
  EXPECT_EQ(control::control_period_us(600.0), 1667u);
  EXPECT_EQ(control::control_period_us(700.0), 1429u);  // 1428.57
  EXPECT_EQ(control::control_period_us(3000.0), 333u);  // 333.33
  EXPECT_EQ(control::control_period_us(500.0), 2000u);
  EXPECT_EQ(control::control_period_us(1000.0), 1000u);
  EXPECT_EQ(control::control_period_us(4000.0), 250u);
  const Robot robot = test::load_robot("unibo-4cable");
  const control::ControllerConfig c = control::make_controller_config(robot, 600.0, bus::WinchLimits{1.5, 10.0});
  EXPECT_EQ(c.master.sync_period_us, 1667u);
  EXPECT_EQ(c.master.drives, 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(same_winch(c.master.drive[i].winch.params, robot.cables[i].winch)) << i;
    EXPECT_EQ(c.master.drive[i].winch.limits.max_speed, 1.5);
    EXPECT_EQ(c.master.drive[i].winch.limits.max_accel, 10.0);
  }
}

// The generator quantises the setpoints with the robot's winches, the master sends them with its own:
// a controller whose two disagree is refused, whichever field differs.
TEST(ControllerConfig, InitRefusesDrivesWhoseWinchIsNotTheRobots) {
  const Robot robot = test::load_robot("unibo-4cable");
  auto controller = std::make_unique<control::WinchController>();
  const control::ControllerConfig good = control::make_controller_config(robot, 1000.0, bus::WinchLimits{1.5, 10.0});
  EXPECT_EQ(controller->init(robot, good), Status::kOk);
  const std::function<void(WinchParams&)> changes[] = {
      [](WinchParams& w) { w.counts_per_rev *= 2; },   [](WinchParams& w) { w.drum_radius *= 1.01; },
      [](WinchParams& w) { w.gear_ratio = 2.0; },      [](WinchParams& w) { w.sign = -w.sign; },
      [](WinchParams& w) { w.length_offset += 1e-3; }, [](WinchParams& w) { w.following_error += 0.01; },
      [](WinchParams& w) { w.node_id = 9; },
  };
  for (const auto& change : changes) {
    control::ControllerConfig bad = good;
    change(bad.master.drive[2].winch.params);
    EXPECT_EQ(controller->init(robot, bad), Status::kWinchMismatch);
    EXPECT_NE(std::string(status_message(Status::kWinchMismatch)).find("winch"), std::string::npos);
  }
}

class EachRobot : public ::testing::TestWithParam<Robot3> {};

TEST_P(EachRobot, AMoveIsAcceptedStreamedAsCheckedAndCompleted) {
  test::ControllerRig rig;
  rig.build(GetParam().name, GetParam().from);
  ASSERT_TRUE(rig.run_until(ControllerState::kHolding, 3000));
  control::CheckedMove move;
  ASSERT_EQ(rig.check(rig.request(rig.start_pose, GetParam().to), move), Status::kOk)
      << status_name(move.report().status);
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  // The stream is the dry run itself: replay it with a fresh generator and compare every setpoint.
  auto replay = std::make_unique<SetpointGenerator>();
  ASSERT_EQ(replay->arm(rig.robot, move.plan()), Status::kOk);
  rig.process();
  ASSERT_EQ(rig.controller->state(), ControllerState::kMoving);
  long k = 0;
  double worst = 0.0;
  while (rig.controller->state() == ControllerState::kMoving && k < 20000) {
    Setpoint expected;
    ASSERT_EQ(replay->process(static_cast<double>(k) * rig.controller->period(), expected), Status::kOk);
    for (int i = 0; i < rig.robot.n; ++i)
      worst = std::fmax(worst, std::fabs(expected.lengths[i] - rig.controller->commanded_lengths()[i]));
    rig.process();
    ++k;
  }
  EXPECT_EQ(worst, 0.0);  // bit for bit
  ASSERT_EQ(rig.controller->state(), ControllerState::kHolding);
  EXPECT_EQ(rig.controller->moves_completed(), 1u);
  EXPECT_EQ(rig.count(EventCode::kMoveStarted), 1);
  EXPECT_EQ(rig.count(EventCode::kMoveCompleted), 1);
  EXPECT_EQ(rig.count(EventCode::kFault), 0);
  // The winches hold where the dry run said they would, and the drives got there.
  for (int i = 0; i < 20; ++i) rig.process();
  for (int i = 0; i < rig.robot.n; ++i) {
    EXPECT_NEAR(rig.controller->commanded_lengths()[i], move.report().tensions.held_lengths[i], 1e-12);
    EXPECT_NEAR(rig.drives.length(i), move.report().tensions.held_lengths[i], 1e-4);
  }
  // Every step the drives received kept the limits (the supervisor's peaks over the stream).
  for (int i = 0; i < rig.robot.n; ++i) {
    EXPECT_LE(rig.controller->peaks().rate[i], rig.controller->limits().cable[i].max_speed);
    EXPECT_LE(rig.controller->peaks().accel[i], rig.controller->limits().cable[i].max_accel);
  }
}

TEST_P(EachRobot, ASequenceOfMovesStartsEachWhereTheLastLeftTheWinches) {
  test::ControllerRig rig;
  rig.build(GetParam().name, GetParam().from);
  ASSERT_TRUE(rig.run_until(ControllerState::kHolding, 3000));
  const Vec6<double> goals[3] = {GetParam().to, GetParam().from, GetParam().to};
  for (int m = 0; m < 3; ++m) {
    control::CheckedMove move;
    ASSERT_EQ(rig.check(rig.request(rig.pose_now(), goals[m]), move), Status::kOk) << m;
    ASSERT_EQ(rig.controller->submit(move), Status::kOk) << m;
    rig.process();
    ASSERT_EQ(rig.controller->state(), ControllerState::kMoving) << m;  // accepted: at its start lengths
    ASSERT_TRUE(rig.run_until(ControllerState::kHolding, 20000)) << m;
  }
  EXPECT_EQ(rig.controller->moves_completed(), 3u);
  EXPECT_EQ(rig.count(EventCode::kMoveRefused), 0);
}

INSTANTIATE_TEST_SUITE_P(Prototypes, EachRobot, ::testing::ValuesIn(kRobots),
                         [](const auto& info) { return std::string(info.param.name).substr(6); });

// ---- refusals before motion -----------------------------------------------------------------------

struct Section6 : ::testing::Test {
  test::ControllerRig rig;
  void SetUp() override {}
  void bring_up(double max_speed = 1.5, double max_accel = 10.0) {
    rig.build("unibo-4cable", kRobots[0].from, max_speed, max_accel);
    ASSERT_TRUE(rig.run_until(ControllerState::kHolding, 3000));
  }
  // A move refused by its check is refused by the controller too, with an event, and nothing moves.
  void expect_refused_by_the_controller(const control::CheckedMove& move) {
    const VecN<double> before = rig.controller->commanded_lengths();
    EXPECT_EQ(rig.controller->submit(move), Status::kRefused);
    for (int k = 0; k < 50; ++k) rig.process();
    EXPECT_EQ(rig.controller->state(), ControllerState::kHolding);
    const control::Event* e = rig.last(EventCode::kCommandRefused);
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(e->status, Status::kRefused);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(rig.controller->commanded_lengths()[i], before[i]);
  }
};

TEST_F(Section6, SlackIsRefusedNamingTheCableAndTheTime) {
  bring_up(2.0, 10.0);  // winches fast enough for STD_T: the tensions are what refuse it
  control::CheckedMove move;
  EXPECT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to, LawKind::kStandard), move), Status::kSlackCable);
  EXPECT_FALSE(move.accepted());
  const TensionPrediction& t = move.report().tensions;
  EXPECT_TRUE(t.worst_cable == 1 || t.worst_cable == 3);  // cables 2 or 4, as in the paper's video
  EXPECT_LT(t.min_tension[t.worst_cable], 0.0);
  EXPECT_GT(t.worst_time, 0.5);
  expect_refused_by_the_controller(move);
}

TEST_F(Section6, SpeedBeyondTheWinchLimitIsRefusedNamingTheCableTheLimitAndTheTime) {
  bring_up(0.5, 10.0);
  control::CheckedMove move;
  EXPECT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move), Status::kSpeedLimit);
  const control::LimitViolation& v = move.report().violation;
  EXPECT_EQ(v.status, Status::kSpeedLimit);
  EXPECT_GE(v.cable, 0);
  EXPECT_GT(std::fabs(v.value), 0.5);
  EXPECT_EQ(v.limit, 0.5);
  EXPECT_GT(v.at, 0.0);
  expect_refused_by_the_controller(move);
}

TEST_F(Section6, AccelerationBeyondTheWinchLimitIsRefused) {
  bring_up(1.5, 0.01);  // the user's --max-cable-accel 0.01
  control::CheckedMove move;
  EXPECT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move), Status::kAccelerationLimit);
  const control::LimitViolation& v = move.report().violation;
  EXPECT_EQ(v.status, Status::kAccelerationLimit);
  EXPECT_GT(std::fabs(v.value), 0.01);
  EXPECT_EQ(v.limit, 0.01);
  EXPECT_LT(v.at, 0.01);  // at the very first steps
  expect_refused_by_the_controller(move);
}

TEST_F(Section6, AMoveFromOtherLengthsIsRefusedAtItsStartNamingTheCable) {
  bring_up();
  control::CheckedMove move;  // accepted, but planned from somewhere else
  ASSERT_EQ(rig.check(rig.request(test::pose(0.46, -0.72, -0.37, 0, 0, 0.12), kRobots[0].to), move), Status::kOk);
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  rig.process();
  EXPECT_EQ(rig.controller->state(), ControllerState::kHolding);
  const control::Event* e = rig.last(EventCode::kMoveRefused);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->status, Status::kStartMismatch);
  EXPECT_GE(e->cable, 0);
  EXPECT_GT(e->value, e->limit);
  EXPECT_EQ(e->limit, rig.config.start_tolerance);
}

TEST_F(Section6, AMoveCheckedAgainstOtherLimitsOrWhileMovingIsRefused) {
  bring_up();
  control::CheckedMove move;
  Plan plan;
  PlanReport report;
  ASSERT_EQ(plan_move(rig.robot, rig.request(rig.start_pose, kRobots[0].to), plan, report), Status::kOk);
  control::SetpointLimits generous = rig.controller->limits();
  for (int i = 0; i < 4; ++i) generous.cable[i].max_accel = 100.0;
  ASSERT_EQ(control::check_move(rig.robot, generous, plan, move), Status::kOk);
  EXPECT_EQ(rig.controller->submit(move), Status::kInvalidArgument);
  ASSERT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move), Status::kOk);
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  EXPECT_EQ(rig.controller->submit(move), Status::kWrongState);  // one pending already
  rig.process();
  EXPECT_EQ(rig.controller->submit(move), Status::kWrongState);  // moving
  EXPECT_EQ(rig.controller->reset_fault(), Status::kWrongState);
  EXPECT_EQ(rig.controller->start(), Status::kWrongState);
  rig.process();
  EXPECT_EQ(rig.count(EventCode::kCommandRefused), 5);
}

// ---- faults, reset, stop, shutdown ---------------------------------------------------------------

TEST_F(Section6, ADriveFaultMidMoveQuickStopsEveryDriveInThatCycleAndAbortsTheMove) {
  bring_up();
  control::CheckedMove move;
  ASSERT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move), Status::kOk);
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  while (rig.controller->move_time() < 0.8) rig.process();
  rig.drives.drive(2).inject_emergency(0x7121);  // motor blocked, on cable 3
  int cycles = 0;
  while (rig.controller->state() == ControllerState::kMoving && cycles < 50) {
    rig.process();
    ++cycles;
  }
  ASSERT_EQ(rig.controller->state(), ControllerState::kFault);
  EXPECT_LE(cycles, 2);                  // the EMCY arrives the next cycle, the fault is seen there
  EXPECT_TRUE(rig.quick_stopped_all());  // in the very cycle the controller saw it
  const control::Event* f = rig.last(EventCode::kFault);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->status, Status::kFault);
  EXPECT_EQ(f->cable, 2);
  EXPECT_EQ(static_cast<bus::FaultCause>(f->detail), bus::FaultCause::kEmergency);
  EXPECT_EQ(f->detail2, 0x7121u);
  const control::Event* a = rig.last(EventCode::kMoveAborted);
  ASSERT_NE(a, nullptr);
  EXPECT_NEAR(a->at, 0.8, 0.01);
  rig.process();
  for (int i = 0; i < 4; ++i)
    if (i != 2) {
      EXPECT_EQ(rig.drives.drive(i).state(), bus::DriveState::kQuickStopActive) << i;
    }
  // Latched: nothing is accepted until a reset.
  EXPECT_EQ(rig.controller->submit(move), Status::kWrongState);

  // The faulted drive slows down on its quick-stop ramp (0x605E = 2, 0x6085): a reset asked for
  // meanwhile waits until its fault reaction is over (reset mid-reaction, it would fault again).
  ASSERT_EQ(rig.drives.drive(2).state(), bus::DriveState::kFaultReactionActive);
  ASSERT_EQ(rig.controller->reset_fault(), Status::kOk);
  int reacting = 0;
  for (; reacting < 1000 && rig.drives.drive(2).state() == bus::DriveState::kFaultReactionActive; ++reacting) {
    rig.process();
    EXPECT_NE(rig.controller->state(), ControllerState::kHolding);
  }
  EXPECT_GT(reacting, 10);  // the ramp's time (v/a), and the reset waited for it
  // Reset: the drives are re-enabled where they stand, without a jump.
  auto moving = [&] {
    for (int i = 0; i < 4; ++i)
      if (rig.drives.drive(i).speed_counts_per_s() != 0.0) return true;
    return false;
  };
  for (int k = 0; k < 1000 && moving(); ++k) rig.process();
  std::int32_t stood[4];
  for (int i = 0; i < 4; ++i) stood[i] = rig.drives.drive(i).position();
  ASSERT_TRUE(rig.run_until(ControllerState::kHolding, 2000));
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(rig.controller->master().drive(i).target_counts, stood[i]) << i;
    EXPECT_EQ(rig.drives.drive(i).position(), stood[i]) << i;
    EXPECT_EQ(rig.drives.drive(i).state(), bus::DriveState::kOperationEnabled) << i;
  }
  EXPECT_EQ(rig.count(EventCode::kFaultReset), 1);
  EXPECT_EQ(rig.count(EventCode::kFault), 1);  // the reset's own latency is not a second fault
}

TEST_F(Section6, QuickStopIsTheDrivesOwnAndLatches) {
  bring_up();
  control::CheckedMove move;
  ASSERT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move), Status::kOk);
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  while (rig.controller->move_time() < 0.5) rig.process();
  ASSERT_EQ(rig.controller->quick_stop(), Status::kOk);
  rig.process();
  EXPECT_EQ(rig.controller->state(), ControllerState::kFault);
  EXPECT_TRUE(rig.quick_stopped_all());
  EXPECT_EQ(rig.count(EventCode::kQuickStop), 1);
  EXPECT_EQ(rig.count(EventCode::kMoveAborted), 1);
  EXPECT_EQ(rig.controller->master().fault().cause, bus::FaultCause::kControllerStop);
}

TEST_F(Section6, AStopDuringAMoveIsShapedAndEndsAtRestShortOfTheGoal) {
  bring_up();
  control::CheckedMove move;
  ASSERT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move), Status::kOk);
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  while (rig.controller->move_time() < 0.9) rig.process();
  ASSERT_EQ(rig.controller->stop_move(), Status::kOk);
  rig.process();
  EXPECT_EQ(rig.controller->state(), ControllerState::kStopping);
  const control::Event* s = rig.last(EventCode::kStopStarted);
  ASSERT_NE(s, nullptr);
  EXPECT_LT(s->value, move.plan().motion.duration());  // at rest sooner than the full move
  ASSERT_TRUE(rig.run_until(ControllerState::kHolding, 10000));
  EXPECT_LT(rig.controller->move_time(), move.plan().motion.duration() + 0.2);
  // Short of the goal: the controlled x stopped between start and goal.
  const Vec6<double> here = rig.pose_now();
  EXPECT_GT(here[0], kRobots[0].from[0] + 0.1);
  EXPECT_LT(here[0], kRobots[0].to[0] - 0.1);
  // The stop kept the winch limits, with no fault.
  EXPECT_EQ(rig.count(EventCode::kFault), 0);
  for (int i = 0; i < 4; ++i) EXPECT_LE(rig.controller->peaks().accel[i], rig.controller->limits().cable[i].max_accel);
  EXPECT_EQ(rig.controller->stop_move(), Status::kWrongState);  // nothing to stop now
}

TEST_F(Section6, ShutdownDisablesEveryDrive) {
  bring_up();
  ASSERT_EQ(rig.controller->shutdown(), Status::kOk);
  ASSERT_TRUE(rig.run_until(ControllerState::kShutdown, 10));
  rig.process();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(rig.drives.drive(i).state(), bus::DriveState::kSwitchOnDisabled);
    EXPECT_EQ(rig.drives.drive(i).nmt(), bus::NmtState::kStopped);
  }
  EXPECT_EQ(rig.count(EventCode::kShutdown), 1);
  EXPECT_EQ(rig.controller->shutdown(), Status::kWrongState);
}

// ---- the drives stop when the controller dies ----------------------------------------------------

// Moving, a drive notices its master's death by the SYNCs first (10 periods and 20 ms: EMCY 0x8250)
// and slows down on its quick-stop ramp at once, long before the heartbeat's consumer time.
TEST_F(Section6, TheDrivesStopWithinTheirConsumerTimeWhenTheControllerDiesMidMove) {
  bring_up();
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(rig.drives.drive(i).heartbeat_consumer(),
              (std::uint32_t{rig.config.master.master_node_id} << 16) | rig.config.master.drive_consumer_ms);
  control::CheckedMove move;
  ASSERT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move), Status::kOk);
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  while (rig.controller->move_time() < 0.7) rig.process();
  // The controller dies mid-move: no more steps, no more frames; the drives live on.
  rig.controller_alive = false;
  const std::uint64_t died = rig.now;
  std::uint64_t faulted = 0;
  std::int32_t frozen[4] = {};
  for (int k = 0; k < 1000; ++k) {
    rig.process();
    bool all = true;
    for (int i = 0; i < 4; ++i) all = all && rig.drives.drive(i).state() == bus::DriveState::kFault;
    if (all && !faulted) {
      faulted = rig.now;
      for (int i = 0; i < 4; ++i) frozen[i] = rig.drives.drive(i).position();
    }
  }
  ASSERT_GT(faulted, 0u) << "the drives kept going without their master";
  const double consumer_ms = rig.config.master.drive_consumer_ms;
  double latest_ms = 0.0;
  for (int i = 0; i < 4; ++i) {
    const host::DriveReaction& r = rig.drives.drive(i).last_reaction();
    ASSERT_TRUE(r.happened && r.fault) << i;
    EXPECT_EQ(r.option, 2) << i;  // the configured fault reaction: slow down on the quick-stop ramp
    EXPECT_GT(std::abs(r.speed_counts_per_s), 0.0) << i;
    const double began_ms = (r.started_us - died) * 1e-3;
    EXPECT_LE(began_ms, consumer_ms) << i;  // within the consumer time, by the SYNCs
    latest_ms = std::max(latest_ms, began_ms);
    EXPECT_EQ(rig.drives.drive(i).sync_losses(), 1) << i;
    EXPECT_EQ(rig.drives.drive(i).position(), frozen[i]) << i;  // the winches stay stopped
  }
  std::printf(
      "master killed mid-move: every drive reacting within %.0f ms and faulted %.0f ms after the "
      "controller died (consumer time %.0f ms)\n",
      latest_ms, (faulted - died) * 1e-3, consumer_ms);
}

// At rest no SYNC loss is a reason to stop: the heartbeat's consumer time is what notices.
TEST_F(Section6, AtRestTheDrivesFaultAtTheirConsumerTimeWhenTheMastersHeartbeatStops) {
  bring_up();
  for (int k = 0; k < 100; ++k) rig.process();
  rig.controller_alive = false;
  const std::uint64_t died = rig.now;
  std::uint64_t faulted = 0;
  std::int32_t stood[4] = {};
  for (int i = 0; i < 4; ++i) stood[i] = rig.drives.drive(i).position();
  for (int k = 0; k < 1000 && !faulted; ++k) {
    rig.process();
    bool all = true;
    for (int i = 0; i < 4; ++i) all = all && rig.drives.drive(i).state() == bus::DriveState::kFault;
    if (all) faulted = rig.now;
  }
  ASSERT_GT(faulted, 0u) << "the drives stayed enabled without their master";
  const double after_ms = (faulted - died) * 1e-3;
  const double consumer_ms = rig.config.master.drive_consumer_ms;
  const double period_ms = rig.config.master.master_heartbeat_ms;
  EXPECT_GE(after_ms, consumer_ms - period_ms);  // not before the consumer time since the last heartbeat
  EXPECT_LE(after_ms, consumer_ms + 2.0);        // and within it
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(rig.drives.drive(i).master_heartbeats_lost(), 1) << i;
    EXPECT_EQ(rig.drives.drive(i).sync_losses(), 0) << i;
    EXPECT_EQ(rig.drives.drive(i).position(), stood[i]) << i;
  }
  std::printf("master heartbeat lost: the drives faulted %.0f ms after the controller died (consumer time %.0f ms)\n",
              after_ms, consumer_ms);
}

// ---- the following-error window ------------------------------------------------------------------

// The window: the robot file's when set, else twice the lag of kFollowingLagPeriods periods at the
// winch's top speed, never under 20 mm; the master's window in counts is the same through the map.
TEST(FollowingWindow, IsTheRobotFilesElseTwiceTheLagAtTopSpeedAndAtLeast20mm) {
  WinchParams p;
  EXPECT_EQ(p.following_error, 0.0);  // unset unless a robot file sets it
  EXPECT_NEAR(bus::following_window(p, bus::WinchLimits{8.0, 4.0}, 2e-3), 2.0 * 8.0 * 3 * 2e-3, 1e-15);  // 96 mm
  EXPECT_NEAR(bus::following_window(p, bus::WinchLimits{8.0, 4.0}, 4e-3), 0.192, 1e-15);
  EXPECT_EQ(bus::following_window(p, bus::WinchLimits{1.5, 10.0}, 1e-3), 0.02);  // 9 mm: the floor
  p.following_error = 0.05;
  EXPECT_EQ(bus::following_window(p, bus::WinchLimits{8.0, 4.0}, 2e-3), 0.05);
  const auto loaded = host::load_robot_file(test::source_path("tests/data/user_robots/user-stadium-4cable.yaml"));
  ASSERT_TRUE(loaded) << loaded.error().message;
  const Robot& stadium = loaded->robot;
  const control::ControllerConfig c = control::make_controller_config(stadium, 500.0, bus::WinchLimits{8.0, 4.0});
  const double per_metre = std::fabs(c.master.drive[0].winch.counts_per_metre());
  EXPECT_EQ(bus::following_window_counts(c.master.drive[0], c.master.sync_period_us), std::llround(0.096 * per_metre));
}

// The supervisor's predicted following error is |l_k - l_{k-3}|: a second route over a seeded random
// stream, and 3 v T on a constant-speed ramp.
TEST(FollowingWindow, ThePredictionIsTheLengthThreePeriodsEarlier) {
  control::SetpointLimits limits;
  limits.n = 2;
  limits.period = 2e-3;
  for (int i = 0; i < 2; ++i) limits.cable[i] = bus::WinchLimits{100.0, 1e6};
  control::SetpointSupervisor s;
  ASSERT_EQ(s.init(limits), Status::kOk);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> step(-1e-3, 1e-3);
  std::vector<double> a{1.0}, b{2.0};
  double l[2] = {1.0, 2.0};
  s.reset(l);
  double peak_a = 0.0, peak_b = 0.0;
  for (int k = 1; k <= 500; ++k) {
    a.push_back(a.back() + step(rng));
    b.push_back(b.back() + 0.004);  // 2 m/s
    l[0] = a.back();
    l[1] = b.back();
    control::LimitViolation v;
    ASSERT_EQ(s.check(l, k * 2e-3, v), Status::kOk) << k;
    const size_t back = static_cast<size_t>(std::max(0, k - 3));
    peak_a = std::max(peak_a, std::fabs(a.back() - a[back]));
    peak_b = std::max(peak_b, std::fabs(b.back() - b[back]));
  }
  EXPECT_NEAR(s.peaks().following[0], peak_a, 1e-15);
  EXPECT_NEAR(s.peaks().following[1], 3 * 2.0 * 2e-3, 1e-12);
  EXPECT_NEAR(peak_b, 0.012, 1e-12);
}

// What the master measures on the drives (single-step simulated drives: their report is exactly three
// periods old) is the dry run's prediction, count for count.
TEST_F(Section6, TheMastersFollowingErrorIsTheDryRunsPrediction) {
  bring_up();
  control::CheckedMove move;
  ASSERT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move), Status::kOk);
  ASSERT_TRUE(move.report().following.fits);
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  std::int64_t peak[4] = {};
  for (int k = 0; k < 20000 && (rig.controller->move_pending() || rig.controller->state() != ControllerState::kHolding);
       ++k) {
    rig.process();
    for (int i = 0; i < 4; ++i) {
      const bus::DriveStatus& d = rig.controller->master().drive(i);
      peak[i] =
          std::max<std::int64_t>(peak[i], std::llabs(static_cast<std::int64_t>(d.target_counts) - d.actual_counts));
    }
  }
  ASSERT_EQ(rig.controller->state(), ControllerState::kHolding);
  for (int i = 0; i < 4; ++i) {
    const double per_metre = std::fabs(rig.config.master.drive[i].winch.counts_per_metre());
    const double predicted = move.report().peaks.following[i] * per_metre;
    std::printf("cable %d: following error predicted %.1f counts, measured %lld counts, window %.1f counts\n", i + 1,
                predicted, static_cast<long long>(peak[i]), move.report().following.window[i] * per_metre);
    EXPECT_NEAR(static_cast<double>(peak[i]), predicted, 1.0) << i;
    EXPECT_GT(peak[i], 0) << i;
  }
}

// A window the robot file sets too narrow for the move: refused before motion, naming both numbers
// and where the window comes from; the fault's words name the window too.
TEST_F(Section6, AMoveWhosePredictedFollowingErrorDoesNotFitTheWindowIsRefused) {
  bring_up();
  Plan plan;
  control::CheckedMove move;
  ASSERT_EQ(rig.check(rig.request(rig.start_pose, kRobots[0].to), move, &plan), Status::kOk);
  Robot narrow = rig.robot;
  for (int i = 0; i < 4; ++i) narrow.cables[i].winch.following_error = 1e-3;
  control::CheckedMove refused;
  EXPECT_EQ(control::check_move(narrow, rig.controller->limits(), plan, refused), Status::kFollowingError);
  const control::MoveReport& r = refused.report();
  ASSERT_GE(r.following.worst_cable, 0);
  EXPECT_FALSE(r.following.fits);
  EXPECT_EQ(r.following.window[r.following.worst_cable], 1e-3);
  EXPECT_GT(r.peaks.following[r.following.worst_cable], 1e-3);
  const std::string why = host::refusal_text(narrow, r);
  EXPECT_NE(why.find("over its following-error window of 1.0 mm"), std::string::npos) << why;
  EXPECT_NE(why.find("winch.following_error"), std::string::npos) << why;
  EXPECT_NE(why.find("--max-cable-speed"), std::string::npos) << why;
  char mm[32];
  std::snprintf(mm, sizeof mm, "%.1f mm", r.peaks.following[r.following.worst_cable] * 1e3);
  EXPECT_NE(why.find(mm), std::string::npos) << why;

  // A drive that stops following (frozen) faults: the words name the error, the window and its source.
  ASSERT_EQ(rig.controller->submit(move), Status::kOk);
  while (rig.controller->move_time() < 0.5) rig.process();
  rig.drives.drive(1).freeze_position(true);
  for (int k = 0; k < 2000 && rig.controller->state() == ControllerState::kMoving; ++k) rig.process();
  ASSERT_EQ(rig.controller->state(), ControllerState::kFault);
  const control::Event* f = rig.last(EventCode::kFault);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(static_cast<bus::FaultCause>(f->detail), bus::FaultCause::kFollowingError);
  EXPECT_NEAR(f->limit, 0.02, 1e-4);  // 1.5 m/s at 1 kHz: the 20 mm floor
  EXPECT_GT(f->value, f->limit);
  const std::string words = host::describe(*f, rig.robot);
  EXPECT_NE(words.find("over its window of 20.0 mm"), std::string::npos) << words;
  EXPECT_NE(words.find("winch.following_error"), std::string::npos) << words;
}

// ---- the per-cycle limit check --------------------------------------------------------------------

TEST(SetpointSupervisor, ChecksEveryStepAndNamesTheFirstCableOverALimit) {
  control::SetpointLimits limits;
  limits.n = 3;
  limits.period = 1e-3;
  for (int i = 0; i < 3; ++i) limits.cable[i] = bus::WinchLimits{0.5, 5.0};
  control::SetpointSupervisor s;
  ASSERT_EQ(s.init(limits), Status::kOk);
  double l[3] = {1.0, 2.0, 3.0};
  s.reset(l);
  control::LimitViolation v;
  // Accelerate cable 2 at 4 m/s² for 100 steps: within the limits, up to 0.4 m/s.
  for (int k = 1; k <= 100; ++k) {
    l[1] += 4.0 * k * 1e-6;  // rate 4 k mm/s after step k
    ASSERT_EQ(s.check(l, k * 1e-3, v), Status::kOk) << k;
  }
  EXPECT_NEAR(s.peaks().rate[1], 0.4, 1e-9);
  EXPECT_NEAR(s.peaks().accel[1], 4.0, 1e-6);
  // A sudden stop of cable 2: 400 m/s² — refused, and the state does not move.
  double stop[3] = {l[0], l[1], l[2]};
  EXPECT_EQ(s.check(stop, 0.101, v), Status::kAccelerationLimit);
  EXPECT_EQ(v.cable, 1);
  EXPECT_NEAR(v.value, -400.0, 1e-3);
  EXPECT_EQ(v.limit, 5.0);
  EXPECT_EQ(v.at, 0.101);
  // Cable 3 jumping 1 mm: 1 m/s, the speed limit first.
  double jump[3] = {l[0], l[1] + 4.0e-4, l[2] + 1e-3};
  EXPECT_EQ(s.check(jump, 0.101, v), Status::kSpeedLimit);
  EXPECT_EQ(v.cable, 2);
  EXPECT_EQ(v.limit, 0.5);
  double nan[3] = {l[0], std::nan(""), l[2]};
  EXPECT_EQ(s.check(nan, 0.101, v), Status::kNotFinite);
  control::SetpointLimits bad = limits;
  bad.cable[1].max_accel = 0.0;
  EXPECT_EQ(s.init(bad), Status::kInvalidArgument);
}

// ---- seeded random moves --------------------------------------------------------------------------

// Random goals around each prototype's workspace, each from where the last one left the winches,
// streamed through the controller at 500 Hz: no step in any cycle over a limit, no accepted move
// predicting a tension below the minimum, and the stream's tensions as predicted.
class RandomMoves : public ::testing::TestWithParam<Robot3> {};

TEST_P(RandomMoves, NoCycleExceedsALimitAndNoAcceptedMoveGoesBelowTheMinimumTension) {
  test::ControllerRig rig;
  rig.build(GetParam().name, GetParam().from, 1.0, 6.0, 500.0);
  ASSERT_TRUE(rig.run_until(ControllerState::kHolding, 3000));
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), duration(0.6, 2.5), alpha(0.1, 0.5);
  const int n = rig.robot.n;
  const CoordinateSplit c = test::controlled(n);
  int planned = 0, accepted = 0, slack = 0, speed = 0, accel = 0, unreachable = 0;
  double worst_rate = 0.0, worst_accel = 0.0, lowest = 1e300;
  const Vec6<double> centre = 0.5 * (GetParam().from + GetParam().to);
  for (int trial = 0; trial < 334; ++trial) {
    const Vec6<double> here = rig.pose_now();
    Vec6<double> goal = here;
    for (int k = 0; k < n; ++k) {
      const int i = c.dependent_at(k);
      const double span = i < 3 ? 0.35 : 0.1;  // m or rad
      goal[i] = centre[i] + span * unit(rng);
    }
    MoveRequest r = rig.request(here, goal);
    r.T = duration(rng);
    r.alpha = alpha(rng);
    r.kind = trial % 3 == 0 ? LawKind::kStandardLong : LawKind::kShaped;
    r.min_tension = 2.0;
    control::CheckedMove move;
    const Status st = rig.check(r, move);
    ++planned;
    if (st == Status::kSlackCable && move.report().status == Status::kSlackCable)
      ++slack;
    else if (st == Status::kSpeedLimit)
      ++speed;
    else if (st == Status::kAccelerationLimit)
      ++accel;
    if (st != Status::kOk) {
      if (move.report().status != st) ++unreachable;  // the planner refused an end or the path
      continue;
    }
    ++accepted;
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(move.report().tensions.min_tension[i], r.min_tension) << trial;
      lowest = std::fmin(lowest, move.report().tensions.min_tension[i]);
    }
    ASSERT_TRUE(rig.run_move(move)) << trial << " " << control::controller_state_name(rig.controller->state());
    ASSERT_EQ(rig.count(EventCode::kFault), 0) << trial;
    ASSERT_EQ(rig.count(EventCode::kMoveRefused), 0) << trial;
    for (int i = 0; i < n; ++i) {
      const auto& peaks = rig.controller->peaks();
      ASSERT_LE(peaks.rate[i], rig.controller->limits().cable[i].max_speed) << trial;
      ASSERT_LE(peaks.accel[i], rig.controller->limits().cable[i].max_accel) << trial;
      worst_rate = std::fmax(worst_rate, peaks.rate[i]);
      worst_accel = std::fmax(worst_accel, peaks.accel[i]);
    }
  }
  EXPECT_EQ(planned, 334);
  EXPECT_GT(accepted, 100);
  std::printf(
      "random moves, %s: %d planned, %d accepted and streamed, refused: %d slack, %d speed, %d acceleration, "
      "%d unreachable ends; worst step %.3f m/s, %.3f m/s^2 (limits 1.0, 6.0); lowest predicted tension %.2f N\n",
      GetParam().name, planned, accepted, slack, speed, accel, unreachable, worst_rate, worst_accel, lowest);
}

INSTANTIATE_TEST_SUITE_P(Prototypes, RandomMoves, ::testing::ValuesIn(kRobots),
                         [](const auto& info) { return std::string(info.param.name).substr(6); });

}  // namespace
}  // namespace cdpr
