// The port the host loop moves frames through: an in-process loopback bus (the embedded default
// when no interface is named) or SocketCAN (vcan0, can0). lib/ never sees it: the controller takes
// received frames in and hands frames to send out. Per-cycle calls allocate nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "cdpr/bus/can_frame.hpp"
#include "cdpr/bus/drive_master.hpp"  // FrameBuffer
#include "cdpr/util/ring_buffer.hpp"

namespace cdpr::host {

class CanPort {
 public:
  virtual ~CanPort() = default;
  // False when the frame could not be sent or queued (counted by the port).
  virtual bool send(const bus::CanFrame& frame) = 0;
  // Moves what has arrived into `out`, up to its free capacity (the rest stays queued for the next
  // call); returns the number moved.
  virtual int receive(bus::FrameBuffer& out) = 0;
  virtual const char* name() const = 0;
  // Drops frames queued for sending but not yet on the wire (after a fault: no stale target may
  // reach a drive later). Nothing to drop by default.
  virtual void discard_pending() {}
};

// A shared in-process bus: a frame sent by one endpoint is received by every other one, in order.
// Each endpoint queues up to kLoopbackQueue frames; a frame that finds a queue full is dropped and
// counted (as a real bus would lose it to an overrun receiver).
inline constexpr int kLoopbackQueue = 1024;

class LoopbackBus {
 public:
  LoopbackBus() = default;
  LoopbackBus(const LoopbackBus&) = delete;
  LoopbackBus& operator=(const LoopbackBus&) = delete;
  // Set-up time only (allocates the endpoint); the endpoint must not outlive the bus.
  std::unique_ptr<CanPort> attach();
  std::uint64_t frames() const { return frames_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  class Endpoint;
  friend class Endpoint;
  std::vector<Endpoint*> endpoints_;  // changed only by attach and by an endpoint's destructor
  std::uint64_t frames_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace cdpr::host
