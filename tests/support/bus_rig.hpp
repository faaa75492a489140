// A DriveMaster and n virtual drives on one CAN port family (loopback or SocketCAN), stepped in
// 1 ms cycles of host::run_bus_cycle: master first, then the drives (host::DriveSimulator), frames moved
// through the ports.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <vector>

#include "cdpr/host/can/bus_cycle.hpp"
#include "cdpr/host/can/can_port.hpp"
#include "cdpr/bus/drive_master.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"

namespace cdpr::test {

struct BusRig {
  host::LoopbackBus loopback;  // declared first: it must outlive the ports attached to it
  std::unique_ptr<host::CanPort> master_port;
  host::DriveSimulator drives;
  bus::MasterConfig config;
  bus::DriveMaster master;
  bus::FrameBuffer rx;       // what the master received in the last cycle
  bus::FrameBuffer last_tx;  // what the master sent in the last cycle
  std::uint64_t now = 1000;
  bool master_alive = true;  // false: the controller died (no more process() calls, no frames)

  // `open` makes one port per participant (default: the loopback bus).
  void build(int n, host::DriveSimulator::PortFactory open = nullptr, bool packed = false) {
    if (!open) open = [this]() -> host::Result<std::unique_ptr<host::CanPort>> { return loopback.attach(); };
    host::Result<std::unique_ptr<host::CanPort>> port = open();
    ASSERT_TRUE(port) << port.error().message;
    master_port = std::move(port).value();
    config.drives = n;
    config.packed = packed;
    std::vector<host::VirtualDriveConfig> dcs;
    std::vector<bus::WinchMap> maps;
    for (int i = 0; i < n; ++i) {
      config.drive[i].winch.params.node_id = i + 1;
      config.drive[i].winch.params.drum_radius = 0.02;
      config.drive[i].winch.params.counts_per_rev = 4096;
      config.drive[i].winch.limits.max_speed = 1.0;
      host::VirtualDriveConfig dc;
      dc.node = static_cast<std::uint8_t>(i + 1);
      dc.initial_counts = 10000 * (i + 1);  // drives start where they are, not at zero
      dcs.push_back(dc);
      maps.push_back(config.drive[i].winch);
    }
    const host::Error e = drives.init(dcs, maps, open);
    ASSERT_FALSE(e) << e.message;
    ASSERT_EQ(master.init(config), Status::kOk);
    ASSERT_EQ(master.start(), Status::kOk);
  }
  host::VirtualDrive& drive(int i) { return drives.drive(i); }
  int count() const { return drives.count(); }
  // The programs' own cycle (host::run_bus_cycle: a new fault drops the stale queued frames); a dead
  // master still has its port drained, and sends nothing.
  void process() {
    if (master_alive) {
      host::run_bus_cycle(master, *master_port, now, rx, last_tx, [this](std::uint64_t t) { drives.process(t); });
    } else {
      rx.clear();
      master_port->receive(rx);
      last_tx.clear();
      drives.process(now);
    }
    now += 1000;
  }
  bool run_until(bus::MasterState s, int max_cycles) {
    for (int k = 0; k < max_cycles; ++k) {
      if (master.state() == s) return true;
      process();
    }
    return master.state() == s;
  }
  // Quick stop (controlword 0x0002 on RPDO2) sent to every drive in the last cycle?
  bool quick_stopped_all() const {
    int seen = 0;
    for (int k = 0; k < last_tx.count; ++k) {
      const auto& f = last_tx.frames[k];
      if (f.id() > bus::kRpdo2Base && f.id() <= bus::kRpdo2Base + 127 && f.len == 2 && f.data[0] == 0x02 &&
          f.data[1] == 0)
        ++seen;
    }
    return seen == count();
  }
};

}  // namespace cdpr::test
