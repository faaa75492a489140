// CAN tests on a real kernel vcan0 (natively where the kernel has SocketCAN, else inside the VM
// runner tools/vcan/run-vcan-tests.sh): the SocketCAN port, and DriveMaster ↔ virtual drives with
// one socket each, as separate nodes on the wire. can-utils' candump records the traffic of the
// bring-up test; the runner checks that capture independently.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include <unistd.h>

#include "bus_rig.hpp"
#include "cdpr/host/can/socketcan_port.hpp"

namespace cdpr {
namespace {

const char* interface_name() {
  const char* e = std::getenv("CDPR_VCAN");
  return e ? e : "vcan0";
}

// Appends everything that has arrived (the port hands over at most a FrameBuffer per call).
int receive_all(host::CanPort& port, std::vector<bus::CanFrame>& out) {
  int total = 0;
  for (;;) {
    bus::FrameBuffer fb;
    const int n = port.receive(fb);
    out.insert(out.end(), fb.frames, fb.frames + fb.count);
    total += n;
    if (fb.count < bus::kMaxFramesPerCycle) return total;
  }
}

std::unique_ptr<host::SocketCanPort> open_socket() {
  host::Result<std::unique_ptr<host::SocketCanPort>> p = host::SocketCanPort::open(interface_name());
  EXPECT_TRUE(p) << p.error().message;
  return p ? std::move(p).value() : nullptr;
}

host::Result<std::unique_ptr<host::CanPort>> open_port() {
  return std::unique_ptr<host::CanPort>(open_socket());
}

TEST(Vcan, WhereThisRuns) {
  ASSERT_TRUE(host::SocketCanPort::kernel_supports_can()) << "no SocketCAN in this kernel: use the VM runner";
  std::printf("vcan tests: real kernel SocketCAN on %s (%s)\n", interface_name(),
              std::getenv("CDPR_IN_VM") ? "inside the VM runner" : "native");
}

TEST(Vcan, FramesArriveInOrderAndFast) {
  auto a = open_socket();
  ASSERT_TRUE(a);
  auto b = open_socket();
  ASSERT_TRUE(b);
  const int n = 20000;
  int received = 0, expected = 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<bus::CanFrame> rx;
  // Takes what has arrived and checks that the counter in the frames runs on without a gap.
  auto drain = [&] {
    rx.clear();
    receive_all(*b, rx);
    for (const auto& f : rx) {
      ASSERT_EQ(bus::get_u32(f.data), static_cast<std::uint32_t>(expected));
      ++expected;
    }
    received += static_cast<int>(rx.size());
  };
  for (int k = 0; k < n; ++k) {
    std::uint8_t d[8];
    bus::put_u32(d, static_cast<std::uint32_t>(k));
    bus::put_u32(d + 4, 0xC0FFEEu);
    ASSERT_TRUE(a->send(bus::make_frame(0x123, d, 8)));
    // Batches of 64, each received before the next is sent: a sender that outruns the kernel's
    // softirq would overflow the device backlog (netdev_max_backlog) and lose frames by design.
    for (int w = 0; k % 64 == 63 && received < k + 1 && w < 1000; ++w) {
      if (w > 0) b->wait_readable(1);
      drain();
    }
  }
  for (int k = 0; k < 100 && received < n; ++k) {
    b->wait_readable(10);
    drain();
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(received, n);
  EXPECT_GT(b->stats().last_rx_timestamp_ns, 0u);  // kernel receive timestamps arrive
  std::printf("SocketCAN throughput on %s: %d frames in %.3f s = %.0f frames/s (ENOBUFS deferrals: %llu)\n",
              interface_name(), n, s, n / s, static_cast<unsigned long long>(a->stats().enobufs));
}

TEST(Vcan, FiltersAndErrorFrames) {
  auto a = open_socket();
  auto b = open_socket();
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(b->set_filters({{0x180, 0x780}}));  // TPDO1 range only
  std::uint8_t d[2] = {1, 2};
  a->send(bus::make_frame(0x181, d, 2));
  a->send(bus::make_frame(0x201, d, 2));                // filtered out
  bus::CanFrame busoff = bus::make_frame(0x040, d, 8);  // CAN_ERR_BUSOFF class bit
  busoff.can_id |= bus::kCanErrFlag;
  a->send(busoff);
  std::vector<bus::CanFrame> rx;
  for (int k = 0; k < 20 && rx.size() < 2; ++k) {
    b->wait_readable(10);
    receive_all(*b, rx);
  }
  ASSERT_EQ(rx.size(), 2u);
  EXPECT_EQ(rx[0].id(), 0x181u);
  EXPECT_TRUE(rx[1].is_error());
  EXPECT_EQ(b->stats().error_frames, 1u);
  EXPECT_TRUE(b->stats().bus_off);
}

// With a token-bucket qdisc on the interface (set up by the runner, CDPR_VCAN_THROTTLED=1), the kernel
// answers writes with ENOBUFS: the port must defer those frames, keep their order and lose none.
TEST(VcanThrottled, EnobufsIsDeferredInOrderNotLost) {
  if (!std::getenv("CDPR_VCAN_THROTTLED")) GTEST_SKIP() << "needs the runner's throttled vcan0 (tc tbf)";
  auto a = open_socket();
  auto b = open_socket();
  ASSERT_TRUE(a && b);
  // Bursts of 200 frames (within the port's deferral bound), each drained before the next, as a
  // cycle that overruns the bus for a moment would produce.
  const int bursts = 10, burst = 200, n = bursts * burst;
  std::vector<bus::CanFrame> rx;
  for (int r = 0; r < bursts; ++r) {
    for (int k = 0; k < burst; ++k) {
      std::uint8_t d[8];
      bus::put_u32(d, static_cast<std::uint32_t>(r * burst + k));
      bus::put_u32(d + 4, 0);
      ASSERT_TRUE(a->send(bus::make_frame(0x321, d, 8))) << "dropped at " << r * burst + k;
    }
    for (int k = 0; k < 2000 && static_cast<int>(rx.size()) < (r + 1) * burst; ++k) {
      a->flush();
      b->wait_readable(1);
      receive_all(*b, rx);
    }
  }
  EXPECT_GT(a->stats().enobufs, 0u) << "the qdisc never pushed back: ENOBUFS was not exercised";
  ASSERT_EQ(static_cast<int>(rx.size()), n);
  for (int k = 0; k < n; ++k) ASSERT_EQ(bus::get_u32(rx[k].data), static_cast<std::uint32_t>(k));
  EXPECT_EQ(a->stats().dropped, 0u);
  std::printf("ENOBUFS on a throttled %s: %llu deferrals, %d frames delivered in order, none lost\n", interface_name(),
              static_cast<unsigned long long>(a->stats().enobufs), n);
  // An overload beyond the bound is reported (send() false, counted), never blocks the cycle; after
  // a fault the controller discards what is still deferred, so nothing stale goes out later.
  int refused = 0;
  for (int k = 0; k < 1000; ++k) refused += a->send(bus::make_frame(0x322, nullptr, 0)) ? 0 : 1;
  EXPECT_GT(refused, 0);
  EXPECT_EQ(a->stats().dropped, static_cast<std::uint64_t>(refused));
  a->discard_pending();
  EXPECT_EQ(a->pending(), 0);
}

struct VcanRig : test::BusRig {
  explicit VcanRig(int n) { build(n, open_port); }
  // Each cycle frames cross the kernel: give them time to arrive.
  void kernel_process() {
    process();
    static_cast<host::SocketCanPort*>(master_port.get())->wait_readable(1);
  }
  void bring_up() {
    for (int k = 0; k < 3000 && master.state() != bus::MasterState::kOperational; ++k) kernel_process();
    ASSERT_EQ(master.state(), bus::MasterState::kOperational)
        << bus::master_state_name(master.state()) << ": " << bus::fault_cause_name(master.fault().cause);
  }
};

TEST(Vcan, DriveMasterBringUpStreamAndShutdown) {
  VcanRig rig(4);
  rig.bring_up();
  auto process = [&] { rig.kernel_process(); };
  double l[4];
  for (int i = 0; i < 4; ++i) l[i] = rig.master.actual_length(i);
  for (int k = 0; k < 300; ++k) {
    for (double& x : l) x += 2e-4;
    ASSERT_EQ(rig.master.set_target_lengths(l, 4), Status::kOk);
    process();
  }
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(rig.master.actual_length(i), l[i], 5e-3);
  ASSERT_EQ(rig.master.shutdown(), Status::kOk);
  for (int k = 0; k < 5; ++k) process();
  EXPECT_EQ(rig.master.state(), bus::MasterState::kStopped);
  for (int di = 0; di < rig.count(); ++di) EXPECT_EQ(rig.drive(di).state(), bus::DriveState::kSwitchOnDisabled);
}

TEST(Vcan, FaultQuickStopsEveryDriveInTheSameCycle) {
  VcanRig rig(4);
  rig.bring_up();
  rig.drive(2).inject_emergency(0x8611);
  for (int k = 0; k < 50 && rig.master.state() == bus::MasterState::kOperational; ++k) rig.kernel_process();
  ASSERT_EQ(rig.master.state(), bus::MasterState::kFault);
  EXPECT_TRUE(rig.quick_stopped_all());
  EXPECT_EQ(rig.master.fault().cause, bus::FaultCause::kEmergency);
  EXPECT_EQ(rig.master.fault().drive, 2);
  // No stale targets after the fault: the master streams no RPDO1 while latched.
  for (int k = 0; k < 5; ++k) {
    rig.process();
    for (int f = 0; f < rig.last_tx.count; ++f) {
      const std::uint32_t id = rig.last_tx.frames[f].id();
      EXPECT_FALSE(id > bus::kRpdo1Base && id <= bus::kRpdo1Base + 127);
    }
  }
}

// The drives stop when the controller dies: the master's heartbeat stops, and each drive faults
// within its consumer time (0x1016, configured by the master at bring-up), across the kernel.
TEST(Vcan, DrivesFaultWhenTheMasterFallsSilent) {
  VcanRig rig(4);
  rig.bring_up();
  for (int k = 0; k < 100; ++k) rig.process();
  rig.master_alive = false;
  const std::uint64_t died = rig.now;
  std::uint64_t faulted = 0;
  for (int k = 0; k < 600 && !faulted; ++k) {
    rig.process();
    usleep(200);  // let the frames cross the kernel as in real time
    bool all = true;
    for (int i = 0; i < 4; ++i) all = all && rig.drive(i).state() == bus::DriveState::kFault;
    if (all) faulted = rig.now;
  }
  ASSERT_GT(faulted, 0u) << "the drives kept going without their master";
  const double ms = (faulted - died) * 1e-3;
  EXPECT_LE(ms, rig.config.drive_consumer_ms + 2.0);
  EXPECT_GE(ms, rig.config.drive_consumer_ms - rig.config.master_heartbeat_ms - 2.0);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(rig.drive(i).master_heartbeats_lost(), 1);
  std::printf("vcan: master silent, the drives faulted %.0f ms later (consumer time %u ms)\n", ms,
              static_cast<unsigned>(rig.config.drive_consumer_ms));
}

}  // namespace
}  // namespace cdpr
