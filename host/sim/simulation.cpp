#include "cdpr/host/sim/simulation.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "cdpr/host/can/socketcan_port.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/telemetry.hpp"

namespace cdpr::host {

Simulation::Simulation() : controller_(std::make_unique<control::WinchController>()) {}
Simulation::~Simulation() = default;

bool Simulation::init(const Robot& robot, const SimulationConfig& config, const Vec6<double>& start,
                      const VecN<double>& lengths, std::string& error) {
  robot_ = &robot;
  config_ = config;
  now_ = config.start_us;
  cycle_ = 0;
  if (controller_->init(robot, config.controller) != Status::kOk) {
    error = "invalid controller configuration (drive node ids 1..127, distinct; positive limits)";
    return false;
  }
  DriveSimulator::PortFactory open;
  if (config.can_interface.empty()) {
    open = [this] { return loopback_.attach(); };
  } else {
    open = [this, &error]() -> std::unique_ptr<CanPort> {
      std::string e;
      auto p = SocketCanPort::open(config_.can_interface, e);
      if (!p) error = e;
      return p;
    };
  }
  port_ = open();
  if (!port_) return false;
  if (!drives_.init(robot, lengths, open, error, config.drives)) return false;
  if (plant_.init(robot, config.plant, period(), lengths, start, error) != Status::kOk) {
    error = "plant: " + error;
    return false;
  }
  for (int i = 0; i < robot.n; ++i) l0_[i] = drives_.length(i);
  seen_slack_ = 0;
  reset_stats();
  return controller_->start() == Status::kOk;
}

void Simulation::reset_stats() {
  stats_ = SimulationStats{};
  stats_.min_tension = VecN<double>::Constant(robot_->n, 1e300);
}

Status Simulation::cycle() {
  const int n = robot_->n;
  const bool socketcan = !config_.can_interface.empty();
  if (commands_) commands_->deliver(*controller_);
  rx_.clear();
  port_->receive(rx_);
  tx_.clear();
  const control::ControllerState before = controller_->state();
  controller_->step(now_, rx_.frames, rx_.count, tx_);
  if (controller_->state() == control::ControllerState::kFault && before != control::ControllerState::kFault)
    port_->discard_pending();  // frames still queued from earlier cycles are stale; the quick stop is not
  for (int k = 0; k < tx_.count; ++k) port_->send(tx_.frames[k]);
  if (socketcan) std::this_thread::sleep_for(std::chrono::microseconds(300));  // across the kernel
  const int substeps = plant_.substeps();
  const double h = plant_.step();
  Status st = Status::kOk;
  for (int s = 0; s < substeps && st == Status::kOk; ++s) {
    drives_.process(now_ + static_cast<std::uint64_t>(std::llround(s * h * 1e6)));
    for (int i = 0; i < n; ++i) {
      l0_before_[i] = l0_[i];
      l0_[i] = drives_.length(i);
    }
    st = plant_.advance(l0_before_, l0_, h);
    for (int i = 0; i < n && st == Status::kOk; ++i) {
      stats_.min_tension[i] = std::fmin(stats_.min_tension[i], plant_.tensions()[i]);
      if (plant_.slack(i)) stats_.slack_time[i] += h;
    }
  }
  if (socketcan) std::this_thread::sleep_for(std::chrono::microseconds(300));
  const int kept = plant_.slack_count() < Plant::kMaxSlackEvents ? plant_.slack_count() : Plant::kMaxSlackEvents;
  stats_.slack_events += kept - seen_slack_;
  seen_slack_ = kept;
  const Vec6<double> pose = plant_.pose();
  stats_.low = stats_.low.cwiseMin(pose);
  stats_.high = stats_.high.cwiseMax(pose);

  event_count_ = 0;
  control::Event e;
  while (event_count_ < kEvents && controller_->pop_event(e)) {
    events_[event_count_++] = e;
    if (telemetry_) telemetry_->push_event(e);
  }
  if (telemetry_) {
    if (telemetry_->telemetry_cycle(cycle_)) {
      cdpr::plant_t pm{};
      pm.utime = static_cast<std::int64_t>(now_);
      const Vec6<double> twist = plant_.twist();
      for (int k = 0; k < 6; ++k) {
        pm.pose[k] = pose[k];
        pm.twist[k] = twist[k];
      }
      pm.n = static_cast<std::int8_t>(n);
      for (int i = 0; i < n; ++i) {
        pm.tensions[i] = plant_.tensions()[i];
        pm.stretch[i] = plant_.lengths()[i] - l0_[i];
        pm.slack[i] = plant_.slack(i);
      }
      pm.slack_events = plant_.slack_count();
      pm.energy = plant_.energy(l0_);
      telemetry_->push_plant(pm);
    }
    telemetry_->after_step(now_, *controller_, cycle_);
  }
  if (commands_) commands_->observe(now_, *controller_);
  now_ += config_.controller.master.sync_period_us;
  ++cycle_;
  return st;
}

}  // namespace cdpr::host
