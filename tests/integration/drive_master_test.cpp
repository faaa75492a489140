// DriveMaster ↔ virtual CiA 402 drives over the in-process loopback bus: bring-up, CSP streaming,
// every supervised fault (quick stop of all drives in the same cycle, latched cause), reset,
// shutdown, malformed frames.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bus_rig.hpp"
#include "cdpr/bus/bus_load.hpp"

namespace cdpr {
namespace {

using bus::FaultCause;
using bus::MasterState;

struct LoopbackRig : test::BusRig {
  explicit LoopbackRig(int n) { build(n); }
};

TEST(DriveMaster, BringsUpFourDrivesWithoutAJump) {
  LoopbackRig rig(4);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000))
      << bus::master_state_name(rig.master.state()) << " " << bus::fault_cause_name(rig.master.fault().cause);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(rig.drive(i).state(), bus::DriveState::kOperationEnabled);
    EXPECT_EQ(rig.drive(i).nmt(), bus::NmtState::kOperational);
    // The target was set to the actual position before enabling: the drive did not move.
    EXPECT_EQ(rig.drive(i).position(), 10000 * (i + 1));
    EXPECT_EQ(rig.master.drive(i).target_counts, 10000 * (i + 1));
  }
  EXPECT_EQ(rig.master.counters().ignored_frames, 0u);
  EXPECT_EQ(rig.master.counters().unexpected_sdo, 0u);
}

TEST(DriveMaster, StreamsTargetsAndReadsPositionsBack) {
  LoopbackRig rig(4);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  double start[4];
  for (int i = 0; i < 4; ++i) start[i] = rig.master.actual_length(i);
  for (int k = 0; k < 1000; ++k) {
    double l[4];
    for (int i = 0; i < 4; ++i) l[i] = start[i] + 0.05 * std::sin(2 * kPi * 0.5 * k * 1e-3) * (i % 2 ? 1 : -1);
    ASSERT_EQ(rig.master.set_target_lengths(l, 4), Status::kOk);
    rig.process();
  }
  for (int i = 0; i < 4; ++i) {
    const double target = rig.config.drive[i].winch.to_length(rig.master.drive(i).target_counts);
    EXPECT_NEAR(rig.master.actual_length(i), target, 2e-3) << i;  // follows within a few ms of motion
  }
  EXPECT_EQ(rig.master.state(), MasterState::kOperational);
  // A length the counts cannot hold, or NaN, is refused and the targets stay (speed and acceleration
  // are the controller's to supervise: control/setpoint_supervisor.hpp).
  std::int32_t before[4];
  for (int i = 0; i < 4; ++i) before[i] = rig.master.drive(i).target_counts;
  double bad[4];
  for (int i = 0; i < 4; ++i) bad[i] = rig.master.actual_length(i);
  bad[2] = 1e9;
  EXPECT_EQ(rig.master.set_target_lengths(bad, 4), Status::kOutOfRange);
  bad[2] = std::nan("");
  EXPECT_EQ(rig.master.set_target_lengths(bad, 4), Status::kNotFinite);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(rig.master.drive(i).target_counts, before[i]);
  EXPECT_EQ(rig.master.set_target_lengths(bad, 3), Status::kInvalidArgument);
}

// A cycle that jitters (a loaded PC: woken up to 0.95 period late, the next cycle then close
// behind) sends every target it sets, each with one SYNC after it: a target set in a cycle and not
// sent would be overwritten unseen, and the drive would move two segments in one period.
TEST(DriveMaster, EveryCycleSendsItsTargetsWithOneSync) {
  LoopbackRig rig(4);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::uint64_t> late(0, 950);  // of a 1000 us period
  const std::uint64_t t0 = rig.now;
  std::uint64_t k = 0;
  // The clock the master sees: the cycle's scheduled time plus how late it woke, from the bring-up
  // on (the SYNCs start in whichever cycle the enabling begins).
  const auto jittered_process = [&] {
    rig.now = t0 + (++k) * rig.config.sync_period_us + late(rng);
    rig.process();
  };
  while (rig.master.state() != MasterState::kOperational && k < 2000) jittered_process();
  ASSERT_EQ(rig.master.state(), MasterState::kOperational);
  double start[4];
  for (int i = 0; i < 4; ++i) start[i] = rig.master.actual_length(i);
  for (int c = 1; c <= 2000; ++c) {
    double l[4];
    for (int i = 0; i < 4; ++i) l[i] = start[i] + 1e-5 * c;  // a new target every cycle
    ASSERT_EQ(rig.master.set_target_lengths(l, 4), Status::kOk);
    jittered_process();
    int syncs = 0, targets = 0;
    bool sync_last = false;
    for (int f = 0; f < rig.last_tx.count; ++f) {
      const std::uint32_t id = rig.last_tx.frames[f].id();
      if (id == 0x080) ++syncs;
      if (id > bus::kRpdo1Base && id <= bus::kRpdo1Base + 127) ++targets;
      sync_last = id == 0x080;
    }
    ASSERT_EQ(syncs, 1) << "cycle " << c;
    ASSERT_EQ(targets, 4) << "cycle " << c;
    ASSERT_TRUE(sync_last) << "cycle " << c << ": the SYNC latches the targets sent before it";
  }
  EXPECT_EQ(rig.master.state(), MasterState::kOperational);
}

struct Injection {
  const char* name;
  FaultCause cause;
  std::function<void(LoopbackRig&)> inject;
};

class FaultInjection : public ::testing::TestWithParam<Injection> {};

TEST_P(FaultInjection, QuickStopsEveryDriveInTheSameCycleAndLatches) {
  LoopbackRig rig(4);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  for (int k = 0; k < 20; ++k) rig.process();
  GetParam().inject(rig);
  int cycles = 0;
  while (rig.master.state() == MasterState::kOperational && cycles < 1000) {
    rig.process();
    ++cycles;
  }
  ASSERT_EQ(rig.master.state(), MasterState::kFault);
  // The cycle that saw the fault sent the quick stop to all four drives.
  EXPECT_TRUE(rig.quick_stopped_all());
  EXPECT_EQ(rig.master.fault().cause, GetParam().cause) << bus::fault_cause_name(rig.master.fault().cause);
  EXPECT_EQ(rig.master.fault().drive, 2);  // node 3, the one at fault
  rig.process();
  // Every drive still listening got it; a rebooted one is pre-operational and disabled anyway.
  for (int di = 0; di < rig.count(); ++di) {
    const auto& d = rig.drive(di);
    if (d.nmt() == bus::NmtState::kOperational) {
      EXPECT_GE(d.quick_stops_received(), 1);
    } else {
      EXPECT_EQ(d.state(), bus::DriveState::kSwitchOnDisabled);
    }
  }
  // Latched: streaming is refused until an explicit reset.
  double l[4] = {1, 1, 1, 1};
  EXPECT_EQ(rig.master.set_target_lengths(l, 4), Status::kWrongState);
  for (int k = 0; k < 50; ++k) rig.process();
  EXPECT_EQ(rig.master.state(), MasterState::kFault);
}

INSTANTIATE_TEST_SUITE_P(
    Causes, FaultInjection,
    ::testing::Values(
        Injection{"emergency", FaultCause::kEmergency, [](LoopbackRig& r) { r.drive(2).inject_emergency(0x8611); }},
        Injection{"statusword", FaultCause::kStatuswordFault, [](LoopbackRig& r) { r.drive(2).enter_fault(); }},
        Injection{"heartbeat", FaultCause::kHeartbeatTimeout, [](LoopbackRig& r) { r.drive(2).stop_heartbeat(true); }},
        Injection{"bootup", FaultCause::kUnexpectedBootUp, [](LoopbackRig& r) { r.drive(2).reboot(); }},
        Injection{"following", FaultCause::kFollowingError,
                  [](LoopbackRig& r) {
                    r.drive(2).freeze_position(true);
                    double l[4];
                    for (int i = 0; i < 4; ++i) l[i] = r.master.actual_length(i);
                    for (int k = 0; k < 1000; ++k) {  // keep moving: the frozen drive falls behind
                      for (int i = 0; i < 4; ++i) l[i] += 0.0009;
                      if (r.master.set_target_lengths(l, 4) != Status::kOk) break;
                      r.process();
                    }
                  }},
        Injection{"tpdo", FaultCause::kMissedTpdo, [](LoopbackRig& r) { r.drive(2).silence_tpdo(true); }}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(DriveMaster, ResetAfterAFaultReEnablesWithoutAJump) {
  LoopbackRig rig(4);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  rig.drive(1).inject_emergency(0x2310);  // overcurrent
  ASSERT_TRUE(rig.run_until(MasterState::kFault, 20));
  EXPECT_EQ(rig.master.fault().cause, FaultCause::kEmergency);
  EXPECT_EQ(rig.master.fault().detail, 0x2310u);
  for (int k = 0; k < 10; ++k) rig.process();
  ASSERT_EQ(rig.master.reset_fault(), Status::kOk);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 500)) << bus::fault_cause_name(rig.master.fault().cause);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(rig.master.drive(i).target_counts, rig.drive(i).position());
}

// A drive that reboots mid-move (a brown-out) comes back pre-operational with its objects at their
// factory values: its quick-stop ramp, reactions and heartbeat consumer are not the ones the master
// wrote. It is never enabled again on those: the master stays faulted until the operator's reset,
// and the reset is a whole bring-up (NMT reset communication, every SDO write again, NMT start)
// before any enabling controlword reaches it.
TEST(DriveMaster, RebootedDriveIsReconfiguredBeforeItIsEnabledAgain) {
  LoopbackRig rig(4);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  for (int k = 0; k < 20; ++k) rig.process();
  const auto configured = [&](int i) {
    const host::VirtualDrive& d = rig.drive(i);
    bus::SdoConfigurator written;
    if (bus::build_drive_configuration(rig.config, i, written) != Status::kOk) return false;
    int same = 0, writes = 0;
    for (int k = 0; k < written.count(); ++k) {
      const bus::SdoWrite& w = written.write(k);
      bool last = !w.read;  // a PDO's COB-ID is written twice (disabled while mapped): its last value counts
      for (int j = k + 1; j < written.count() && last; ++j)
        last = written.write(j).index != w.index || written.write(j).subindex != w.subindex;
      if (!last) continue;
      ++writes;
      same += d.object(w.index, w.subindex) == w.value;
    }
    return writes > 10 && same == writes;
  };
  ASSERT_TRUE(configured(2));
  rig.drive(2).reboot();
  ASSERT_TRUE(rig.run_until(MasterState::kFault, 20));
  EXPECT_EQ(rig.master.fault().cause, FaultCause::kUnexpectedBootUp);
  EXPECT_EQ(rig.master.fault().drive, 2);
  EXPECT_TRUE(rig.master.needs_reconfiguration());
  EXPECT_FALSE(configured(2));                  // factory values: 0x605E, 0x6085, 0x1016 ... lost
  for (int k = 0; k < 500; ++k) rig.process();  // no reset: nothing is enabled again
  EXPECT_EQ(rig.master.state(), MasterState::kFault);
  EXPECT_EQ(rig.drive(2).state(), bus::DriveState::kSwitchOnDisabled);
  ASSERT_EQ(rig.master.reset_fault(), Status::kOk);
  bool booting = false, enable_before_configured = false;
  for (int k = 0; k < 3000 && rig.master.state() != MasterState::kOperational; ++k) {
    rig.process();
    booting = booting || rig.master.state() == MasterState::kBooting;
    for (int f = 0; f < rig.last_tx.count; ++f) {
      const bus::CanFrame& fr = rig.last_tx.frames[f];
      const bool enabling = fr.id() == bus::kRpdo2Base + 3 && fr.len == 2 && (fr.data[0] & 0x0F) == 0x0F;
      enable_before_configured = enable_before_configured || (enabling && !configured(2));
    }
  }
  ASSERT_EQ(rig.master.state(), MasterState::kOperational) << bus::fault_cause_name(rig.master.fault().cause);
  EXPECT_TRUE(booting);
  EXPECT_FALSE(enable_before_configured);
  EXPECT_FALSE(rig.master.needs_reconfiguration());
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(configured(i)) << i;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(rig.master.drive(i).target_counts, rig.drive(i).position()) << i;
}

// A reboot during the stop of another fault is remembered too: the reset then re-configures.
TEST(DriveMaster, RebootDuringAnotherFaultStillReconfigures) {
  LoopbackRig rig(3);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  rig.drive(0).inject_emergency(0x2310);
  ASSERT_TRUE(rig.run_until(MasterState::kFault, 20));
  rig.drive(1).reboot();
  for (int k = 0; k < 20; ++k) rig.process();
  EXPECT_EQ(rig.master.fault().cause, FaultCause::kEmergency);  // the first cause stays latched
  EXPECT_TRUE(rig.master.needs_reconfiguration());
  ASSERT_EQ(rig.master.reset_fault(), Status::kOk);
  ASSERT_TRUE(rig.run_until(MasterState::kBooting, 200));
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 3000)) << bus::fault_cause_name(rig.master.fault().cause);
  EXPECT_EQ(rig.drive(1).nmt(), bus::NmtState::kOperational);
}

TEST(DriveMaster, RefusedTransitionIsAnEnableTimeout) {
  LoopbackRig rig(2);
  rig.drive(1).refuse_transitions(true);
  ASSERT_TRUE(rig.run_until(MasterState::kFault, 3000));
  EXPECT_EQ(rig.master.fault().cause, FaultCause::kEnableTimeout);
  EXPECT_EQ(rig.master.fault().drive, 1);
}

TEST(DriveMaster, ShutdownDisablesAndStops) {
  LoopbackRig rig(3);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  ASSERT_EQ(rig.master.shutdown(), Status::kOk);
  rig.process();
  rig.process();
  EXPECT_EQ(rig.master.state(), MasterState::kStopped);
  for (int di = 0; di < rig.count(); ++di) {
    const auto& d = rig.drive(di);
    EXPECT_EQ(d.state(), bus::DriveState::kSwitchOnDisabled);
    EXPECT_EQ(d.nmt(), bus::NmtState::kStopped);
  }
}

TEST(DriveMaster, MalformedFramesAreIgnoredAndCounted) {
  LoopbackRig rig(2);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  auto noise = rig.loopback.attach();
  std::uint8_t b[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  noise->send(bus::make_frame(0x181, b, 3));  // TPDO of node 1 with a wrong length
  noise->send(bus::make_frame(0x123, b, 8));  // unknown COB-ID
  noise->send(bus::make_frame(0x709, b, 1));  // heartbeat of a node not on this bus
  bus::SdoResponse ack;
  ack.index = 0x6060;
  noise->send(bus::sdo_response_frame(1, ack));  // unsolicited SDO response (valid, but nobody asked)
  bus::CanFrame err = bus::make_frame(0x000, b, 8);
  err.can_id |= bus::kCanErrFlag;
  noise->send(err);
  rig.process();
  EXPECT_EQ(rig.master.state(), MasterState::kOperational);
  EXPECT_GE(rig.master.counters().ignored_frames, 3u);
  EXPECT_EQ(rig.master.counters().error_frames, 1u);  // an error frame without bus-off: counted, not a fault
  EXPECT_GE(rig.master.counters().unexpected_sdo, 1u);
}

TEST(DriveMaster, BusOffIsAFaultOfTheWholeBus) {
  LoopbackRig rig(2);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  auto controller = rig.loopback.attach();
  std::uint8_t b[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  bus::CanFrame busoff = bus::make_frame(0, b, 8);
  busoff.can_id = bus::kCanErrFlag | bus::kCanErrBusOff;
  controller->send(busoff);
  rig.process();
  EXPECT_EQ(rig.master.state(), MasterState::kFault);
  EXPECT_EQ(rig.master.fault().cause, FaultCause::kBusOff);
  EXPECT_EQ(rig.master.fault().drive, -1);
  EXPECT_TRUE(rig.quick_stopped_all());
  EXPECT_EQ(rig.master.counters().error_frames, 1u);
}

// The bus-load remedy as a master option: paired 8-byte targets (dummy-mapped halves), lean TPDOs.
TEST(DriveMasterPacked, BringsUpStreamsAndSupervisesWithTheLeanLayout) {
  test::BusRig rig;
  rig.build(4, nullptr, true);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000)) << bus::fault_cause_name(rig.master.fault().cause);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(rig.drive(i).position(), 10000 * (i + 1));  // no jump
  double l[4];
  for (int i = 0; i < 4; ++i) l[i] = rig.master.actual_length(i);
  int heartbeats = 0;
  for (int k = 0; k < 300; ++k) {
    for (int i = 0; i < 4; ++i) l[i] += (i % 2 ? 3e-4 : -3e-4);
    ASSERT_EQ(rig.master.set_target_lengths(l, 4), Status::kOk);
    rig.process();
    // Each SYNC cycle: two 8-byte target frames and the SYNC; every 50th the master's heartbeat;
    // nothing else from the master.
    int rpdo = 0, sync = 0, heartbeat = 0, other = 0;
    for (int f = 0; f < rig.last_tx.count; ++f) {
      const auto& fr = rig.last_tx.frames[f];
      if (fr.id() == 0x080)
        ++sync;
      else if (fr.id() > bus::kRpdo1Base && fr.id() <= bus::kRpdo1Base + 127 && fr.len == 8)
        ++rpdo;
      else if (fr.id() == bus::kHeartbeatBase + rig.config.master_node_id && fr.len == 1)
        ++heartbeat;
      else
        ++other;
    }
    EXPECT_EQ(rpdo, 2);
    EXPECT_EQ(sync, 1);
    EXPECT_LE(heartbeat, 1);
    EXPECT_EQ(other, 0);
    heartbeats += heartbeat;
  }
  EXPECT_EQ(heartbeats, 6);  // 300 ms at one per 50 ms
  // Drive 1 and drive 2 (one frame, two halves) each took their own half.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(rig.master.actual_length(i), l[i], 3e-3) << i;
  EXPECT_EQ(rig.drive(1).target(), rig.master.drive(1).target_counts);
  EXPECT_EQ(rig.master.counters().ignored_frames, 0u);
  // A drive fault is seen through the event-driven statusword TPDO.
  rig.drive(3).enter_fault();
  ASSERT_TRUE(rig.run_until(MasterState::kFault, 10));
  EXPECT_EQ(rig.master.fault().cause, FaultCause::kStatuswordFault);
  EXPECT_EQ(rig.master.fault().drive, 3);
  EXPECT_TRUE(rig.quick_stopped_all());
  // The same layout in the bus-load model.
  const bus::BusLoad model = bus::bus_load(bus::BusConfig{4, 1000, 1e6, true, 0}, 0.7);
  EXPECT_EQ(model.bits_per_cycle,
            bus::worst_case_frame_bits(0) + 2 * bus::worst_case_frame_bits(8) + 4 * bus::worst_case_frame_bits(4));
}

TEST(DriveMasterPacked, OddDriveCountSendsAHalfEmptyLastFrame) {
  test::BusRig rig;
  rig.build(3, nullptr, true);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  double l[3];
  for (int i = 0; i < 3; ++i) l[i] = rig.master.actual_length(i) + 1e-4;
  ASSERT_EQ(rig.master.set_target_lengths(l, 3), Status::kOk);
  for (int k = 0; k < 50; ++k) rig.process();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(rig.drive(i).target(), rig.master.drive(i).target_counts);
}

// Found by the fuzzer: a drive reporting a position at the end of the int32 range must give a
// following-error fault, not an overflow.
TEST(DriveMaster, ExtremePositionsAreAFollowingErrorNotAnOverflow) {
  LoopbackRig rig(2);
  ASSERT_TRUE(rig.run_until(MasterState::kOperational, 2000));
  rig.drive(0).freeze_position(true);
  auto liar = rig.loopback.attach();
  std::uint8_t b[6];
  bus::put_u16(b, 0x0027);
  bus::put_u32(b + 2, 0x80000000u);  // INT32_MIN
  liar->send(bus::make_frame(bus::kTpdo1Base + 1, b, 6));
  rig.process();
  rig.process();
  EXPECT_EQ(rig.master.state(), MasterState::kFault);
  EXPECT_EQ(rig.master.fault().cause, FaultCause::kFollowingError);
  EXPECT_EQ(rig.master.fault().drive, 0);
  EXPECT_GT(rig.master.fault().detail, 0x7FFFFFFFu);
}

TEST(DriveMaster, BadConfigurationIsRefused) {
  bus::DriveMaster m;
  bus::MasterConfig c;
  EXPECT_EQ(m.init(c), Status::kInvalidArgument);  // no drives
  c.drives = 2;
  c.drive[0].winch.params.node_id = 3;
  c.drive[1].winch.params.node_id = 3;
  EXPECT_EQ(m.init(c), Status::kInvalidArgument);  // duplicate node
  c.drive[1].winch.params.node_id = 200;
  EXPECT_EQ(m.init(c), Status::kInvalidArgument);
}

}  // namespace
}  // namespace cdpr
