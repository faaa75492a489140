// The drives' side of a simulated cycle: one VirtualDrive per cable, each on its own CAN port (the
// loopback bus's endpoints, or SocketCAN sockets on vcan0), started at the counts of given cable
// lengths. process(now) lets every drive take what reached it, act, and send its replies: the same
// code for winch-controller's simulated drives, the host simulation and the tests. Set-up allocates;
// process() does not.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/host/can/can_port.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/bus/winch_map.hpp"
#include "cdpr/host/sim/plant_settings.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/host/sim/virtual_drive.hpp"

namespace cdpr::host {

struct SimulatedDriveSettings {
  double max_speed = 3.0;        // m/s of cable: the drive's own speed limit (in counts through its winch map)
  double time_constant_s = 0.0;  // the position loop's lag behind the interpolated CSP command
  DriveTorqueSettings torque;    // what 0x6077 reports (the robot file's sim.drives)
};

class DriveSimulator {
 public:
  using PortFactory = std::function<Result<std::unique_ptr<CanPort>>()>;
  // One drive per cable of `robot`, at the counts of `lengths` (its winch map), each on a port made
  // by `open`; the port's error, or kOutOfRange when a length has no drive counts.
  Error init(const Robot& robot, const VecN<double>& lengths, const PortFactory& open,
             const SimulatedDriveSettings& settings = {});
  // The same from explicit drives: one per entry, with the winch map its length() uses.
  Error init(const std::vector<VirtualDriveConfig>& drives, const std::vector<bus::WinchMap>& maps,
             const PortFactory& open);
  void process(std::uint64_t now_us);

  int count() const { return static_cast<int>(drives_.size()); }
  VirtualDrive& drive(int i) { return drives_[static_cast<size_t>(i)]; }
  const VirtualDrive& drive(int i) const { return drives_[static_cast<size_t>(i)]; }
  // The cable length drive i's motor position stands for (its winch map, unrounded counts).
  double length(int i) const;

 private:
  std::vector<VirtualDrive> drives_;
  std::vector<std::unique_ptr<CanPort>> ports_;
  std::vector<bus::WinchMap> maps_;
  bus::FrameBuffer rx_, tx_;
};

}  // namespace cdpr::host
