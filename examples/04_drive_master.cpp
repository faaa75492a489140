// 04: the CANopen CiA 402 master with four simulated drives on the in-process loopback bus: bring-up
// (NMT, SDO configuration, the CiA 402 state machine), then cyclic synchronous position targets every
// 1 ms SYNC and the drives' positions read back. Time comes in (process(now)); nothing reads a clock.
// With a real bus the same master runs over SocketCAN (winch-controller --can can0).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/bus/drive_master.hpp"
#include "cdpr/host/can/bus_cycle.hpp"
#include "cdpr/host/can/can_port.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"

int main() {
  using namespace cdpr;
  const int n = 4;
  host::LoopbackBus loopback;  // outlives the ports attached to it
  std::unique_ptr<host::CanPort> port = loopback.attach();
  bus::MasterConfig config;
  config.drives = n;
  std::vector<host::VirtualDriveConfig> drives;
  std::vector<bus::WinchMap> maps;
  for (int i = 0; i < n; ++i) {
    config.drive[i].winch.params.node_id = i + 1;
    config.drive[i].winch.params.drum_radius = 0.02;
    config.drive[i].winch.params.counts_per_rev = 4096;
    host::VirtualDriveConfig d;
    d.node = static_cast<std::uint8_t>(i + 1);
    d.initial_counts = 40000 + 1000 * i;  // the winches are where they are: no jump at enable
    drives.push_back(d);
    maps.push_back(config.drive[i].winch);
  }
  host::DriveSimulator sim;
  const host::Error e =
      sim.init(drives, maps, [&]() -> host::Result<std::unique_ptr<host::CanPort>> { return loopback.attach(); });
  if (e) {
    std::fprintf(stderr, "drives: %s\n", e.message.c_str());
    return 1;
  }
  bus::DriveMaster master;
  if (master.init(config) != Status::kOk || master.start() != Status::kOk) return 1;
  bus::FrameBuffer rx, tx;
  std::uint64_t now = 1000;
  double start[n] = {};
  bool ramping = false;
  int ramp_ms = 0;  // ms into the ramp
  for (int cycle = 0; cycle < 4000; ++cycle, now += 1000) {
    // The programs' own cycle: receive, process, drop stale frames on a new fault, send; then the drives.
    host::run_bus_cycle(master, *port, now, rx, tx, [&](std::uint64_t t) { sim.process(t); });
    if (master.state() == bus::MasterState::kFault) {
      std::fprintf(stderr, "fault: %s\n", bus::fault_cause_name(master.fault().cause));
      return 1;
    }
    if (master.state() != bus::MasterState::kOperational) continue;
    if (!ramping) {
      for (int i = 0; i < n; ++i) start[i] = master.actual_length(i);
      std::printf("operational after %.3f s; cable lengths", (now - 1000) * 1e-6);
      for (int i = 0; i < n; ++i) std::printf(" %.4f", start[i]);
      std::printf(" m\n");
      ramping = true;
    }
    // Every cable pays out 0.1 m/s for a second, then holds.
    if (ramp_ms < 1000) ++ramp_ms;
    const double s = 0.1 * ramp_ms * 1e-3;
    double target[n];
    for (int i = 0; i < n; ++i) target[i] = start[i] + s;
    master.set_target_lengths(target, n);
    if (ramp_ms == 1000 && cycle % 500 == 0) {
      std::printf("t %.3f s:", now * 1e-6);
      for (int i = 0; i < n; ++i) std::printf(" %.4f", master.actual_length(i));
      std::printf(" m\n");
    }
  }
  std::printf("after the ramp:");
  for (int i = 0; i < n; ++i) std::printf(" %.4f (target %.4f)", master.actual_length(i), start[i] + 0.1);
  std::printf(" m\n");
  return master.state() == bus::MasterState::kOperational ? 0 : 1;
}
