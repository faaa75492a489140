// The drives' own reactions (issue 20): the master writes the quick stop option (0x605A), the fault
// reaction (0x605E) and the quick-stop ramp (0x6085, the winch's acceleration limit) at bring-up,
// and the virtual drives honour them. Killed mid-move, the master's heartbeat stops; each drive
// faults within its consumer time (0x1016) and slows down on the ramp: stop time v/a, distance v²/2a.
#include <gtest/gtest.h>

#include <cmath>

#include "bus_rig.hpp"

namespace cdpr {
namespace {

using bus::DriveState;
using bus::MasterState;

constexpr int kDrives = 4;
constexpr double kSpeed = 0.3;  // m/s of cable when the master dies
constexpr double kAccel = 5.0;  // m/s², the winches' limit (the quick-stop ramp)

struct ReactionRig : test::BusRig {
  explicit ReactionRig(int quick_stop_option = 6, int fault_reaction = 2) {
    for (int i = 0; i < kDrives; ++i) {
      config.drive[i].winch.limits.max_accel = kAccel;
      config.drive[i].winch.params.quick_stop_option = quick_stop_option;
      config.drive[i].winch.params.fault_reaction = fault_reaction;
    }
    build(kDrives);
  }
  double counts_per_metre(int i) const { return std::fabs(config.drive[i].winch.counts_per_metre()); }
  // Operational, then every cable paying out at kSpeed (alternating signs) for `cycles` ms.
  void move(int cycles) {
    ASSERT_TRUE(run_until(MasterState::kOperational, 2000)) << bus::fault_cause_name(master.fault().cause);
    double start[kDrives];
    for (int i = 0; i < kDrives; ++i) start[i] = master.actual_length(i);
    for (int k = 1; k <= cycles; ++k) {
      double l[kDrives];
      for (int i = 0; i < kDrives; ++i) l[i] = start[i] + (i % 2 ? 1.0 : -1.0) * kSpeed * k * 1e-3;
      ASSERT_EQ(master.set_target_lengths(l, kDrives), Status::kOk);
      process();
    }
  }
  bool all_still() {
    for (int i = 0; i < kDrives; ++i)
      if (drive(i).speed_counts_per_s() != 0.0) return false;
    return true;
  }
};

TEST(DriveReactions, TheMasterWritesThemAtBringUp) {
  ReactionRig rig(6, 2);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  for (int i = 0; i < kDrives; ++i) {
    EXPECT_EQ(rig.drive(i).object(0x605A, 0), 6u) << i;  // the factory's 2 overwritten
    EXPECT_EQ(rig.drive(i).object(0x605E, 0), 2u) << i;  // the factory's 0 overwritten
    EXPECT_EQ(rig.drive(i).object(0x6007, 0), 1u) << i;
    EXPECT_NEAR(rig.drive(i).object(0x6085, 0), kAccel * rig.counts_per_metre(i), 0.5) << i;
  }
}

// SIGKILL of the master mid-move: no more SYNCs, targets or heartbeats. Each drive extrapolates its
// last speed while the SYNCs are late, faults on their loss (EMCY 0x8250) long before the consumer
// time, and slows down on the quick-stop ramp: v/a and v²/2a; the consumer's timeout follows.
TEST(DriveReactions, AKilledMasterLeavesEveryDriveSlowingDownOnTheQuickStopRamp) {
  ReactionRig rig(6, 2);
  rig.move(400);
  rig.master_alive = false;
  const std::uint64_t died = rig.now;
  for (int k = 0; k < 400; ++k) rig.process();  // past the consumer time (200 ms)
  for (int i = 0; i < kDrives; ++i) {
    const host::DriveReaction& r = rig.drive(i).last_reaction();
    ASSERT_TRUE(r.happened) << i;
    EXPECT_TRUE(r.fault) << i;
    EXPECT_EQ(r.option, 2) << i;
    EXPECT_EQ(rig.drive(i).state(), DriveState::kFault) << i;
    EXPECT_EQ(rig.drive(i).sync_losses(), 1) << i;
    EXPECT_EQ(rig.drive(i).master_heartbeats_lost(), 1) << i;
    const double v = kSpeed * rig.counts_per_metre(i), a = kAccel * rig.counts_per_metre(i);
    const double after_ms = (static_cast<double>(r.started_us) - static_cast<double>(died)) * 1e-3;
    EXPECT_LE(after_ms, host::kSyncLossUs * 1e-3 + 2.0) << i;      // 20 ms here, well inside 200 ms
    EXPECT_NEAR(std::fabs(r.speed_counts_per_s), v, 1000.0) << i;  // whole counts: ±1 count per 1 ms period
    EXPECT_NEAR(r.deceleration, a, 0.5) << i;
    const double speed = std::fabs(r.speed_counts_per_s);  // the last period's, in whole counts
    EXPECT_NEAR((static_cast<double>(r.stopped_us) - static_cast<double>(r.started_us)) * 1e-6, speed / a, 2e-3) << i;
    EXPECT_NEAR(std::fabs(r.distance_counts), speed * speed / (2.0 * a), 0.02 * speed * speed / (2.0 * a) + 2.0) << i;
    std::printf(
        "drive %d: master killed, reaction after %.1f ms from %.0f counts/s, at rest %.1f ms later over %.0f counts\n",
        i + 1, after_ms, std::fabs(r.speed_counts_per_s), (r.stopped_us - r.started_us) * 1e-3,
        std::fabs(r.distance_counts));
  }
}

// At rest, a silent master is the heartbeat consumer's to notice (no SYNC loss: the drive holds).
TEST(DriveReactions, AtRestTheConsumerTimeDecides) {
  ReactionRig rig(6, 2);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  for (int k = 0; k < 100; ++k) rig.process();
  rig.master_alive = false;
  for (int k = 0; k < 400; ++k) rig.process();
  for (int i = 0; i < kDrives; ++i) {
    EXPECT_EQ(rig.drive(i).sync_losses(), 0) << i;
    EXPECT_EQ(rig.drive(i).master_heartbeats_lost(), 1) << i;
    EXPECT_EQ(rig.drive(i).state(), DriveState::kFault) << i;
    EXPECT_EQ(rig.drive(i).last_reaction().distance_counts, 0.0) << i;
  }
}

// A fault of the drive's own mid-move (an EMCY): fault reaction 2 on the quick-stop ramp.
TEST(DriveReactions, AFaultMidMoveSlowsDownOnTheRampByV2Over2A) {
  ReactionRig rig(6, 2);
  rig.move(400);
  rig.drive(2).inject_emergency(0x2310);  // CiA 301: continuous over-current
  const std::uint64_t t0 = rig.now;
  rig.process();
  const host::DriveReaction& r = rig.drive(2).last_reaction();
  ASSERT_TRUE(r.happened);
  EXPECT_TRUE(r.fault);
  const double v = kSpeed * rig.counts_per_metre(2), a = kAccel * rig.counts_per_metre(2);
  EXPECT_NEAR(std::fabs(r.speed_counts_per_s), v, 1000.0);  // whole counts: ±1 count per 1 ms period
  EXPECT_EQ(rig.drive(2).state(), DriveState::kFaultReactionActive);
  for (int k = 0; k < 1000 && rig.drive(2).speed_counts_per_s() != 0.0; ++k) rig.process();
  EXPECT_EQ(rig.drive(2).state(), DriveState::kFault);
  const double stop_s = (static_cast<double>(r.stopped_us) - static_cast<double>(t0)) * 1e-6;
  const double speed = std::fabs(r.speed_counts_per_s);
  EXPECT_NEAR(stop_s, speed / a, 2e-3);  // 60 ms at 0.3 m/s and 5 m/s²
  EXPECT_NEAR(std::fabs(r.distance_counts), speed * speed / (2.0 * a), 0.02 * speed * speed / (2.0 * a) + 2.0);
  // Along the direction it was moving.
  EXPECT_GT(r.distance_counts * r.speed_counts_per_s, 0.0);
  std::printf("fault reaction 2: %.0f counts/s stopped in %.1f ms over %.0f counts (v/a %.1f ms, v^2/2a %.0f)\n", speed,
              stop_s * 1e3, std::fabs(r.distance_counts), speed / a * 1e3, speed * speed / (2.0 * a));
}

TEST(DriveReactions, FaultReactionZeroDisablesAtOnce) {
  ReactionRig rig(6, 0);
  rig.move(400);
  rig.drive(1).inject_emergency(0x2310);
  rig.process();
  const host::DriveReaction& r = rig.drive(1).last_reaction();
  ASSERT_TRUE(r.happened);
  EXPECT_EQ(r.option, 0);
  EXPECT_EQ(rig.drive(1).state(), DriveState::kFault);
  EXPECT_EQ(r.distance_counts, 0.0);
  EXPECT_EQ(r.stopped_us, r.started_us);
}

// A quick stop from the master (its own fault handling: every drive in the same cycle) ramps too:
// option 6 stays in quick stop active, option 2 ends switched on disabled.
TEST(DriveReactions, QuickStopOptionsSixAndTwo) {
  for (const int option : {6, 2}) {
    ReactionRig rig(option, 2);
    rig.move(400);
    ASSERT_EQ(rig.master.quick_stop(0), Status::kOk);
    for (int k = 0; k < 1000 && (!rig.drive(0).last_reaction().happened || !rig.all_still()); ++k) rig.process();
    for (int i = 0; i < kDrives; ++i) {
      const host::DriveReaction& r = rig.drive(i).last_reaction();
      ASSERT_TRUE(r.happened) << option << " " << i;
      EXPECT_FALSE(r.fault);
      EXPECT_EQ(r.option, option);
      const double a = kAccel * rig.counts_per_metre(i), speed = std::fabs(r.speed_counts_per_s);
      EXPECT_GT(speed, 0.9 * kSpeed * rig.counts_per_metre(i)) << option << " " << i;
      EXPECT_NEAR(std::fabs(r.distance_counts), speed * speed / (2.0 * a), 0.02 * speed * speed / (2.0 * a) + 2.0);
      EXPECT_EQ(rig.drive(i).state(), option == 6 ? DriveState::kQuickStopActive : DriveState::kSwitchOnDisabled);
    }
  }
}

TEST(DriveReactions, AnOptionTheMasterHasNoRampForIsRefused) {
  bus::MasterConfig config;
  config.drives = 1;
  config.drive[0].winch.params.node_id = 1;
  ASSERT_EQ(bus::check_master_config(config), Status::kOk);
  for (const int bad : {1, 3, 4, 5, 7, 8, -1, 9}) {
    config.drive[0].winch.params.quick_stop_option = bad;
    EXPECT_EQ(bus::check_master_config(config), Status::kInvalidArgument) << bad;
  }
  config.drive[0].winch.params.quick_stop_option = 6;
  for (const int bad : {1, 3, 4, -1}) {
    config.drive[0].winch.params.fault_reaction = bad;
    EXPECT_EQ(bus::check_master_config(config), Status::kInvalidArgument) << bad;
  }
  config.drive[0].winch.params.fault_reaction = 2;
  config.drive[0].winch.limits.max_accel = 0.0;  // no ramp
  EXPECT_EQ(bus::check_master_config(config), Status::kInvalidArgument);
}

}  // namespace
}  // namespace cdpr
