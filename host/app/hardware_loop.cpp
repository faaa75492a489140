#include "cdpr/host/app/hardware_loop.hpp"

#include "cdpr/host/can/bus_cycle.hpp"
#include "cdpr/host/can/socketcan_port.hpp"

namespace cdpr::host {

HardwareLoop::HardwareLoop() : controller_(std::make_unique<control::WinchController>()) {}
HardwareLoop::~HardwareLoop() = default;

Error HardwareLoop::init(const Robot& robot, const control::ControllerConfig& config, const std::string& can_interface,
                         const VecN<double>& lengths, const SimulatedDriveSettings& drives) {
  if (const Status st = controller_->init(robot, config); st != Status::kOk)
    return make_error(st, std::string("invalid drive configuration: ") + status_message(st));
  std::string error;
  if (can_interface.empty()) {
    port_ = loopback_.attach();
    if (!drives_.init(
            robot, lengths, [this] { return loopback_.attach(); }, error, drives))
      return make_error(Status::kInvalidArgument, error);
    simulated_ = true;
    return Error::ok();
  }
  port_ = SocketCanPort::open(can_interface, error);
  if (!port_) return make_error(Status::kInvalidArgument, error);
  return Error::ok();
}

Status HardwareLoop::cycle(std::uint64_t now_us, std::uint64_t late_cycles) {
  if (observer_) observer_->before_step(*controller_);
  // The step fails only on a controller never initialised; a fault is an event.
  const Status st = run_bus_cycle(*controller_, *port_, now_us, rx_, tx_, [this](std::uint64_t now) {
    if (simulated_) drives_.process(now);
  });
  event_count_ = 0;
  control::Event e;
  while (event_count_ < kEvents && controller_->pop_event(e)) events_[event_count_++] = e;
  if (observer_) {
    CycleSample sample;
    sample.now_us = now_us;
    sample.cycle = cycle_;
    sample.late_cycles = late_cycles;
    sample.controller = controller_.get();
    sample.events = events_;
    sample.event_count = event_count_;
    observer_->after_step(sample);
  }
  ++cycle_;
  return st;
}

}  // namespace cdpr::host
