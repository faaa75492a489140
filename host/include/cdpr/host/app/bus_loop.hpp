// winch-controller's control loop: the controller on a CAN port (SocketCAN, or the in-process
// loopback bus with one simulated CiA 402 drive per cable behind it). One cycle: the observer's
// commands, the one bus cycle (host/can/bus_cycle.hpp), the simulated drives if any, the events, a
// sample to the observer. Set-up allocates; process() does not.
// With the loopback, the simulated drives live in this process: a stall of the process (a loaded
// host, SIGSTOP) stalls their world with the controller, it is no SYNC loss a drive on a real bus
// would see. So that world's clock, the controller's and the drives', advances by at most two
// periods per cycle (a drive calls a SYNC lost after 10); on a real bus the real time is used.
#pragma once

#include <memory>
#include <string>

#include "cdpr/control/winch_controller.hpp"
#include "cdpr/host/can/can_port.hpp"
#include "cdpr/host/control/control_loop.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"

namespace cdpr::host {

class BusLoop final : public ControlLoop {
 public:
  BusLoop();
  ~BusLoop() override;
  // The controller configured (not started); the port: SocketCAN `can_interface`, or with "" the
  // loopback bus and simulated drives at the counts of `lengths`.
  Error init(const Robot& robot, const control::ControllerConfig& config, const std::string& can_interface,
             const VecN<double>& lengths, const SimulatedDriveSettings& drives);
  bool simulated() const { return simulated_; }
  const DriveSimulator& drives() const { return drives_; }

  Status process(std::uint64_t now_us, std::uint64_t late_cycles) override;
  control::WinchController& controller() override { return *controller_; }
  int event_count() const override { return events_.count(); }
  const control::Event& event(int k) const override { return events_[k]; }
  void set_observer(CycleObserver* observer) override { observer_ = observer; }

 private:
  LoopbackBus loopback_;  // before the ports attached to it
  std::unique_ptr<CanPort> port_;
  DriveSimulator drives_;
  bool simulated_ = false;
  // The loopback's world clock (below): the last real time seen and the world's time then.
  std::uint64_t period_us_ = 0, last_real_us_ = 0, world_us_ = 0;
  bool clock_started_ = false;
  std::uint64_t world_time(std::uint64_t now_us);
  std::unique_ptr<control::WinchController> controller_;
  CycleObserver* observer_ = nullptr;
  bus::FrameBuffer rx_, tx_;
  std::uint64_t cycle_ = 0;
  PeriodEvents events_;
};

}  // namespace cdpr::host
