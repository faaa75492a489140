#include "cdpr/host/app/bus_loop.hpp"

#include <algorithm>

#include <cerrno>
#include <cstring>

#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "cdpr/host/can/bus_cycle.hpp"
#include "cdpr/host/can/socketcan_port.hpp"

namespace cdpr::host {
namespace {

// Whether `name` exists and is up: a missing or down interface may come up later (at boot, or a
// USB adapter plugged in): kUnavailable, which the program retries; no SocketCAN in this kernel or
// a name too long will not change: kInvalidArgument.
Error interface_ready(const std::string& name) {
  if (name.size() >= IFNAMSIZ) return make_error(Status::kInvalidArgument, "--can " + name + ": the name is too long");
  if (!SocketCanPort::kernel_supports_can())
    return make_error(Status::kInvalidArgument,
                      "--can " + name + ": this kernel has no SocketCAN (socket(PF_CAN) fails: modprobe can can-raw)");
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return make_error(Status::kInvalidArgument, std::string("socket: ") + std::strerror(errno));
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
  const int rc = ioctl(fd, SIOCGIFFLAGS, &ifr);
  const int err = errno;
  close(fd);
  if (rc != 0)
    return make_error(err == ENODEV ? Status::kUnavailable : Status::kInvalidArgument,
                      "CAN interface " + name + ": " + std::strerror(err) +
                          (err == ENODEV ? " (not there yet: is the adapter plugged in, its driver loaded?)" : ""));
  if (!(ifr.ifr_flags & IFF_UP))
    return make_error(Status::kUnavailable, "CAN interface " + name + " is down (ip link set " + name +
                                                " type can bitrate 1000000 && ip link set " + name + " up)");
  return Error::ok();
}

}  // namespace

BusLoop::BusLoop() : controller_(std::make_unique<control::WinchController>()) {}
BusLoop::~BusLoop() = default;

Error BusLoop::init(const Robot& robot, const control::ControllerConfig& config, const std::string& can_interface,
                    const VecN<double>& lengths, const SimulatedDriveSettings& drives) {
  if (const Status st = controller_->init(robot, config); st != Status::kOk)
    return make_error(st, std::string("invalid drive configuration: ") + status_message(st));
  period_us_ = config.master.sync_period_us;
  clock_started_ = false;
  if (can_interface.empty()) {
    port_ = loopback_.attach();
    const DriveSimulator::PortFactory attach = [this]() -> Result<std::unique_ptr<CanPort>> {
      return std::unique_ptr<CanPort>(loopback_.attach());
    };
    if (Error e = drives_.init(robot, lengths, attach, drives)) return e;
    simulated_ = true;
    return Error::ok();
  }
  if (Error e = interface_ready(can_interface)) return e;
  Result<std::unique_ptr<SocketCanPort>> port = SocketCanPort::open(can_interface);
  if (!port) return port.error();
  port_ = std::move(port).value();
  return Error::ok();
}

std::uint64_t BusLoop::world_time(std::uint64_t now_us) {
  if (!simulated_) return now_us;
  if (!clock_started_) {
    clock_started_ = true;
    world_us_ = now_us;
  } else if (now_us > last_real_us_) {
    world_us_ += std::min<std::uint64_t>(now_us - last_real_us_, 2 * period_us_);
  }
  last_real_us_ = now_us;
  return world_us_;
}

Status BusLoop::process(std::uint64_t real_now_us, std::uint64_t late_cycles) {
  const std::uint64_t now_us = world_time(real_now_us);
  if (observer_) observer_->before_process(*controller_);
  // The step fails only on a controller never initialised; a fault is an event.
  const Status st = run_bus_cycle(*controller_, *port_, now_us, rx_, tx_, [this](std::uint64_t now) {
    if (simulated_) drives_.process(now);
  });
  events_.collect(*controller_);
  if (observer_) observer_->after_process(events_.sample(now_us, cycle_, late_cycles, *controller_));
  ++cycle_;
  return st;
}

}  // namespace cdpr::host
