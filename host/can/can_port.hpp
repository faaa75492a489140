// The port the host loop moves frames through: an in-process loopback bus (the embedded default
// when no interface is named) or SocketCAN (vcan0, can0). lib/ never sees it: DriveMaster takes
// received frames in and hands frames to send out.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/bus/can_frame.hpp"

namespace cdpr::host {

class CanPort {
 public:
  virtual ~CanPort() = default;
  virtual bool send(const bus::CanFrame& frame) = 0;
  // Appends what arrived; returns the number appended.
  virtual int receive(std::vector<bus::CanFrame>& out) = 0;
  virtual std::string name() const = 0;
};

// A shared in-process bus: a frame sent by one endpoint is received by every other one, in order.
class LoopbackBus {
 public:
  std::unique_ptr<CanPort> attach();
  std::uint64_t frames() const { return frames_; }

 private:
  class Endpoint;
  friend class Endpoint;
  std::vector<std::deque<bus::CanFrame>*> queues_;
  std::uint64_t frames_ = 0;
};

}  // namespace cdpr::host
