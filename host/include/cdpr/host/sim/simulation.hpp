// The host simulation's lock-step cycle, one implementation for cdpr-sim and the tests:
//   commands (LCM) → controller step → bus → simulated drives → plant substeps → telemetry
// The controller is the deployed one (control::WinchController); the bus is the loopback bus or a
// SocketCAN interface (controller and drives then on separate sockets of, say, vcan0); the drives
// interpolate their CSP targets and the plant reads their positions at every substep, linear within
// each. Statistics since reset_stats(): per cable the minimum tension and the slack time, per pose
// coordinate the range, and the slack events. Set-up allocates; cycle() does not.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cdpr/host/can/can_port.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"
#include "cdpr/host/sim/plant.hpp"

namespace cdpr::host {

class Telemetry;
class CommandListener;

struct SimulationConfig {
  control::ControllerConfig controller;  // as winch-controller configures it
  PlantSettings plant;
  SimulatedDriveSettings drives;
  std::string can_interface;             // "" = the in-process loopback bus
  std::uint64_t start_us = 1000;         // the clock of the first cycle
};

struct SimulationStats {
  VecN<double> min_tension;              // N, per cable
  double slack_time[kMaxCables] = {};    // s, per cable
  int slack_events = 0;
  Vec6<double> low = Vec6<double>::Constant(1e300), high = Vec6<double>::Constant(-1e300);  // the plant's pose
  double half_range(int coordinate) const { return high[coordinate] >= low[coordinate] ? 0.5 * (high[coordinate] - low[coordinate]) : 0.0; }
};

class Simulation {
 public:
  Simulation();
  ~Simulation();
  // The drives at the lengths of `start` (a static equilibrium of the rigid model) and the plant at
  // rest on its elastic cables there. False with `error` set when a port, the drives or the plant
  // cannot be set up.
  bool init(const Robot& robot, const SimulationConfig& config, const Vec6<double>& start, const VecN<double>& lengths,
            std::string& error);
  // Optional: telemetry after each cycle, commands before each.
  void attach(Telemetry* telemetry, CommandListener* commands) {
    telemetry_ = telemetry;
    commands_ = commands;
  }
  // One control period. kOk, or the plant's failure (it left the workspace).
  Status cycle();

  control::WinchController& controller() { return *controller_; }
  const control::WinchController& controller() const { return *controller_; }
  Plant& plant() { return plant_; }
  DriveSimulator& drives() { return drives_; }
  std::uint64_t now_us() const { return now_; }     // the next cycle's clock
  double time() const { return (now_ - config_.start_us) * 1e-6; }  // s simulated
  std::uint64_t cycles() const { return cycle_; }
  double period() const { return config_.controller.master.sync_period_us * 1e-6; }
  // The events of the last cycle (popped from the controller; also handed to the telemetry).
  int event_count() const { return event_count_; }
  const control::Event& event(int k) const { return events_[k]; }

  void reset_stats();
  const SimulationStats& stats() const { return stats_; }

 private:
  const Robot* robot_ = nullptr;
  SimulationConfig config_;
  LoopbackBus loopback_;
  std::unique_ptr<CanPort> port_;
  DriveSimulator drives_;
  Plant plant_;
  std::unique_ptr<control::WinchController> controller_;
  Telemetry* telemetry_ = nullptr;
  CommandListener* commands_ = nullptr;
  bus::FrameBuffer rx_, tx_;
  double l0_[kMaxCables] = {}, l0_before_[kMaxCables] = {};
  std::uint64_t now_ = 1000, cycle_ = 0;
  int seen_slack_ = 0;
  static constexpr int kEvents = control::kEventCapacity;
  control::Event events_[kEvents];
  int event_count_ = 0;
  SimulationStats stats_;
};

}  // namespace cdpr::host
