#include "cdpr/host/sim/simulation.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>

#include "cdpr/host/can/bus_cycle.hpp"
#include "cdpr/host/can/socketcan_port.hpp"

namespace cdpr::host {

namespace {
// The drives start at the counts the controller's robot gives `lengths`; through the plant robot's
// winches (its drums, gears and encoder zeros) those counts are the cables' true lengths.
Error lengths_in(const Robot& world, const Robot& model, const VecN<double>& lengths, VecN<double>& out) {
  if (world.n != model.n)
    return make_error(Status::kInvalidArgument, "the plant's robot has " + std::to_string(world.n) +
                                                    " cables, the controller's " + std::to_string(model.n));
  for (int i = 0; i < model.n; ++i) {
    if (std::strcmp(world.cables[i].name, model.cables[i].name) != 0 ||
        world.cables[i].winch.node_id != model.cables[i].winch.node_id)
      return make_error(Status::kInvalidArgument,
                        std::string("cable ") + std::to_string(i + 1) + ": the plant's robot has '" +
                            world.cables[i].name + "' on node " + std::to_string(world.cables[i].winch.node_id) +
                            ", the controller's '" + model.cables[i].name + "' on node " +
                            std::to_string(model.cables[i].winch.node_id) + ": the drives must be the same");
    std::int32_t counts = 0;
    if (bus::WinchMap{model.cables[i].winch, {}}.to_counts(lengths[i], counts) != Status::kOk)
      return make_error(Status::kInvalidArgument, std::string("cable ") + model.cables[i].name +
                                                      ": its start length has no drive counts (winch settings)");
    out[i] = bus::WinchMap{world.cables[i].winch, {}}.to_length(counts);
  }
  return Error::ok();
}
}  // namespace

Simulation::Simulation() : controller_(std::make_unique<control::WinchController>()) {}
Simulation::~Simulation() = default;

Error Simulation::init(const Robot& robot, const SimulationConfig& config, const Vec6<double>& start,
                       const VecN<double>& lengths) {
  robot_ = &robot;
  config_ = config;
  now_ = config.start_us;
  cycle_ = 0;
  if (const Status st = controller_->init(robot, config.controller); st != Status::kOk)
    return make_error(st, std::string("controller configuration: ") + status_message(st) +
                              " (drive node ids 1..127, distinct; positive limits; the robot's winches)");
  DriveSimulator::PortFactory open;
  if (config.can_interface.empty()) {
    open = [this]() -> Result<std::unique_ptr<CanPort>> { return std::unique_ptr<CanPort>(loopback_.attach()); };
  } else {
    open = [this]() -> Result<std::unique_ptr<CanPort>> {
      Result<std::unique_ptr<SocketCanPort>> p = SocketCanPort::open(config_.can_interface);
      if (!p) return p.error();
      return std::unique_ptr<CanPort>(std::move(p).value());
    };
  }
  Result<std::unique_ptr<CanPort>> port = open();
  if (!port) return port.error();
  port_ = std::move(port).value();
  const Robot& world = config.plant_robot != nullptr ? *config.plant_robot : robot;
  VecN<double> true_lengths = lengths;
  if (Error e = lengths_in(world, robot, lengths, true_lengths)) return e;
  SimulatedDriveSettings drive_settings = config.drives;
  drive_settings.torque = config.plant.drives;  // the plant's drives sense its tensions
  if (Error e = drives_.init(world, true_lengths, open, drive_settings)) return e;
  if (Error e = plant_.init(world, config.plant, period(), true_lengths, start))
    return make_error(e.status, "plant: " + e.message);
  for (int i = 0; i < robot.n; ++i) {
    l0_[i] = drives_.length(i);
    drives_.drive(i).set_cable_tension(plant_.tensions()[i]);  // at rest on its cables
  }
  seen_slack_ = 0;
  reset_stats();
  if (const Status st = controller_->start(); st != Status::kOk)
    return make_error(st, std::string("the controller did not start: ") + status_message(st));
  return Error::ok();
}

void Simulation::reset_stats() {
  stats_ = SimulationStats{};
  stats_.min_tension = VecN<double>::Constant(robot_->n, 1e300);
}

// The plant's substeps over one period, reading the drives at each; the statistics.
Status Simulation::advance_plant() {
  const int n = robot_->n;
  const int substeps = plant_.substeps();
  const double h = plant_.step_size();
  Status st = Status::kOk;
  for (int s = 0; s < substeps && st == Status::kOk; ++s) {
    drives_.process(now_ + static_cast<std::uint64_t>(std::llround(s * h * 1e6)));
    for (int i = 0; i < n; ++i) {
      l0_before_[i] = l0_[i];
      l0_[i] = drives_.length(i);
    }
    st = plant_.integrate(l0_before_, l0_, h);
    for (int i = 0; i < n && st == Status::kOk; ++i) {
      stats_.min_tension[i] = std::fmin(stats_.min_tension[i], plant_.tensions()[i]);
      if (plant_.slack(i)) stats_.slack_time[i] += h;
      drives_.drive(i).set_cable_tension(plant_.tensions()[i]);  // the load each motor holds (0x6077)
    }
  }
  return st;
}

void Simulation::sample_plant() {
  const int n = robot_->n;
  PlantSample& p = plant_sample_;
  p.n = n;
  p.pose = plant_.pose();
  p.twist = plant_.twist();
  for (int i = 0; i < n; ++i) {
    p.tensions[i] = plant_.tensions()[i];
    p.stretch[i] = plant_.lengths()[i] - l0_[i];
    p.slack[i] = plant_.slack(i);
  }
  p.slack_events = plant_.slack_count();
  p.energy = plant_.energy(l0_);
}

Status Simulation::process(std::uint64_t now_us, std::uint64_t late_cycles) {
  now_ = now_us;
  const bool socketcan = !config_.can_interface.empty();
  if (observer_) observer_->before_process(*controller_);
  Status plant = Status::kOk;
  // The step fails only on a controller never initialised; a fault is an event.
  const Status step = run_bus_cycle(*controller_, *port_, now_, rx_, tx_, [&](std::uint64_t) {
    if (socketcan) std::this_thread::sleep_for(std::chrono::microseconds(300));  // across the kernel
    plant = advance_plant();
    if (socketcan) std::this_thread::sleep_for(std::chrono::microseconds(300));
  });
  const int kept = plant_.slack_count() < Plant::kMaxSlackEvents ? plant_.slack_count() : Plant::kMaxSlackEvents;
  stats_.slack_events += kept - seen_slack_;
  seen_slack_ = kept;
  const Vec6<double> pose = plant_.pose();
  stats_.low = stats_.low.cwiseMin(pose);
  stats_.high = stats_.high.cwiseMax(pose);

  events_.collect(*controller_);
  if (observer_) {
    CycleSample sample = events_.sample(now_, cycle_, late_cycles, *controller_);
    if (observer_->wants_plant(cycle_)) {
      sample_plant();
      sample.plant = &plant_sample_;
    }
    observer_->after_process(sample);
  }
  now_ += config_.controller.master.sync_period_us;
  ++cycle_;
  return step != Status::kOk ? step : plant;
}

}  // namespace cdpr::host
