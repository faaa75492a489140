// A DriveMaster and n virtual drives on one CAN port family (loopback or SocketCAN), stepped in
// 1 ms cycles: master first, then each drive, frames moved through the ports.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <vector>

#include "can/can_port.hpp"
#include "cdpr/bus/drive_master.hpp"
#include "sim/virtual_drive.hpp"

namespace cdpr::test {

struct BusRig {
  host::LoopbackBus loopback;  // declared first: it must outlive the ports attached to it
  std::unique_ptr<host::CanPort> master_port;
  std::vector<std::unique_ptr<host::CanPort>> drive_ports;
  std::vector<host::VirtualDrive> drives;
  bus::MasterConfig config;
  bus::DriveMaster master;
  bus::FrameBuffer last_tx;  // what the master sent in the last cycle
  std::uint64_t now = 1000;

  // `open` makes one port per participant (default: the loopback bus).
  void build(int n, std::function<std::unique_ptr<host::CanPort>()> open = nullptr, bool packed = false) {
    if (!open) open = [this] { return loopback.attach(); };
    master_port = open();
    config.drives = n;
    config.packed = packed;
    for (int i = 0; i < n; ++i) {
      config.drive[i].winch.params.node_id = i + 1;
      config.drive[i].winch.params.drum_radius = 0.02;
      config.drive[i].winch.params.counts_per_rev = 4096;
      config.drive[i].winch.limits.max_speed = 1.0;
      drive_ports.push_back(open());
      host::VirtualDriveConfig dc;
      dc.node = static_cast<std::uint8_t>(i + 1);
      dc.initial_counts = 10000 * (i + 1);  // drives start where they are, not at zero
      drives.emplace_back(dc);
    }
    ASSERT_EQ(master.init(config), Status::kOk);
    ASSERT_EQ(master.start(), Status::kOk);
  }
  void cycle() {
    std::vector<bus::CanFrame> rx;
    master_port->receive(rx);
    last_tx.clear();
    master.process(now, rx.data(), static_cast<int>(rx.size()), last_tx);
    for (int k = 0; k < last_tx.count; ++k) master_port->send(last_tx.frames[k]);
    for (size_t i = 0; i < drives.size(); ++i) {
      std::vector<bus::CanFrame> in, out;
      drive_ports[i]->receive(in);
      drives[i].process(now, in, out);
      for (const auto& f : out) drive_ports[i]->send(f);
    }
    now += 1000;
  }
  bool run_until(bus::MasterState s, int max_cycles) {
    for (int k = 0; k < max_cycles; ++k) {
      if (master.state() == s) return true;
      cycle();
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
    return seen == static_cast<int>(drives.size());
  }
};

}  // namespace cdpr::test
