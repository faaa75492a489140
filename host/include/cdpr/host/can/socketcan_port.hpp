// A SocketCAN raw-socket port (vcan0, can0): non-blocking with poll, receive filters, error frames
// (bus-off, controller problems) counted and reported, kernel receive timestamps, and ENOBUFS
// (the interface's transmit queue is full) handled by keeping the frame for the next cycle instead
// of blocking the cycle or dropping it silently.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/host/can/can_port.hpp"
#include "cdpr/host/error.hpp"

namespace cdpr::host {

struct SocketCanStats {
  std::uint64_t sent = 0, received = 0;
  std::uint64_t enobufs = 0;  // sends deferred because the queue was full
  std::uint64_t dropped = 0;  // frames dropped because even the deferral queue was full
  std::uint64_t error_frames = 0;
  bool bus_off = false;
  std::uint64_t last_rx_timestamp_ns = 0;  // kernel receive time of the last frame
};

class SocketCanPort : public CanPort {
 public:
  // Opens and binds `interface`: kUnavailable when the interface is not there (yet), kInvalidArgument
  // when the kernel has no SocketCAN or the name is bad, kIoError when it cannot be bound.
  static Result<std::unique_ptr<SocketCanPort>> open(const std::string& interface);
  ~SocketCanPort() override;
  bool send(const bus::CanFrame& frame) override;
  int receive(bus::FrameBuffer& out) override;
  const char* name() const override { return interface_.c_str(); }
  // Only frames whose (id & mask) == (filter & mask) pass; error frames always do.
  bool set_filters(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& id_mask);
  // The socket, for a program that polls several ports (tools/vcan/bus_faults.cpp).
  int descriptor() const { return fd_; }
  // Waits up to timeout_ms for a frame (0: just check).
  bool wait_readable(int timeout_ms);
  // Retries deferred frames (called by send and receive too).
  void flush();
  // Drops deferred frames, e.g. after a fault or a bus-off: no stale target reaches a drive later.
  void discard_pending() override { deferred_.clear(); }
  int pending() const { return deferred_.size(); }
  const SocketCanStats& stats() const { return stats_; }
  // Whether this kernel has SocketCAN at all.
  static bool kernel_supports_can();

 private:
  SocketCanPort(int fd, std::string interface) : fd_(fd), interface_(std::move(interface)) {}
  int fd_ = -1;
  std::string interface_;
  static constexpr int kMaxDeferred = 256;
  RingBuffer<bus::CanFrame, kMaxDeferred> deferred_;  // fixed: the cycle never allocates
  SocketCanStats stats_;
};

}  // namespace cdpr::host
