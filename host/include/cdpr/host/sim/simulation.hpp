// The host simulation's lock-step cycle, one implementation for cdpr-sim and the tests:
//   observer (commands) → the bus cycle (host/can/bus_cycle.hpp: receive, controller step, discard on
//   a fault, send) → simulated drives → plant substeps → observer (a plain sample: telemetry)
// The controller is the deployed one (control::WinchController); the bus is the loopback bus or a
// SocketCAN interface (controller and drives then on separate sockets of, say, vcan0); the drives
// interpolate their CSP targets and the plant reads their positions at every substep, linear within
// each. Statistics since reset_stats(): per cable the minimum tension and the slack time, per pose
// coordinate the range, and the slack events. Set-up allocates; process() does not. It knows no
// telemetry: whoever listens is a CycleObserver (host/lcm's LcmObserver for LCM).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cdpr/control/winch_controller.hpp"
#include "cdpr/host/can/can_port.hpp"
#include "cdpr/host/control/control_loop.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"
#include "cdpr/host/sim/plant.hpp"

namespace cdpr::host {

struct SimulationConfig {
  control::ControllerConfig controller;  // as winch-controller configures it (control::make_controller_config)
  PlantSettings plant;
  SimulatedDriveSettings drives;
  std::string can_interface;      // "" = the in-process loopback bus
  std::uint64_t start_us = 1000;  // the clock of the first cycle
  // The robot the plant and the drives are (cdpr-sim --plant-robot: its geometry, inertia, CoM and
  // winches, encoder zeros included), when it is not the controller's: the controller, the planner
  // and the predictions keep the robot given to init(). nullptr: the same robot. Same cables (count,
  // names, node ids), or init() refuses.
  const Robot* plant_robot = nullptr;
};

struct SimulationStats {
  VecN<double> min_tension;            // N, per cable
  double slack_time[kMaxCables] = {};  // s, per cable
  int slack_events = 0;
  Vec6<double> low = Vec6<double>::Constant(1e300), high = Vec6<double>::Constant(-1e300);  // the plant's pose
  double half_range(int coordinate) const {
    return high[coordinate] >= low[coordinate] ? 0.5 * (high[coordinate] - low[coordinate]) : 0.0;
  }
};

class Simulation final : public ControlLoop {
 public:
  Simulation();
  ~Simulation() override;
  // The drives at the lengths of `start` (a static equilibrium of the rigid model) and the plant at
  // rest on its elastic cables there; the controller started. An Error naming the part (the
  // controller's configuration, a port, the drives, the plant) when one cannot be set up.
  Error init(const Robot& robot, const SimulationConfig& config, const Vec6<double>& start,
             const VecN<double>& lengths);
  // Optional: who hears each cycle (commands before it, a sample after it).
  void set_observer(CycleObserver* observer) override { observer_ = observer; }
  // One control period at the simulation's own clock (now_us()); kOk, or the plant's failure (it left
  // the workspace).
  Status process() { return process(now_, 0); }
  // The same at `now_us` (a runner's simulated clock; the next cycle's clock is now_us + the period).
  Status process(std::uint64_t now_us, std::uint64_t late_cycles) override;

  control::WinchController& controller() override { return *controller_; }
  const control::WinchController& controller() const { return *controller_; }
  Plant& plant() { return plant_; }
  const Plant& plant() const { return plant_; }
  DriveSimulator& drives() { return drives_; }
  std::uint64_t now_us() const { return now_; }                     // the next cycle's clock
  double time() const { return (now_ - config_.start_us) * 1e-6; }  // s simulated
  std::uint64_t cycles() const { return cycle_; }
  double period() const { return config_.controller.master.sync_period_us * 1e-6; }
  // The events of the last cycle (popped from the controller; also handed to the observer).
  int event_count() const override { return events_.count(); }
  const control::Event& event(int k) const override { return events_[k]; }

  void reset_stats();
  const SimulationStats& stats() const { return stats_; }

 private:
  Status advance_plant();
  void sample_plant();

  const Robot* robot_ = nullptr;
  SimulationConfig config_;
  LoopbackBus loopback_;
  std::unique_ptr<CanPort> port_;
  DriveSimulator drives_;
  Plant plant_;
  std::unique_ptr<control::WinchController> controller_;
  CycleObserver* observer_ = nullptr;
  bus::FrameBuffer rx_, tx_;
  double l0_[kMaxCables] = {}, l0_before_[kMaxCables] = {};
  std::uint64_t now_ = 1000, cycle_ = 0;
  int seen_slack_ = 0;
  PeriodEvents events_;
  PlantSample plant_sample_;
  SimulationStats stats_;
};

}  // namespace cdpr::host
