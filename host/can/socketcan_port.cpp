#include "cdpr/host/can/socketcan_port.hpp"

#include <cerrno>
#include <cstring>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

namespace cdpr::host {

static_assert(sizeof(can_frame) == sizeof(bus::CanFrame), "bus::CanFrame mirrors struct can_frame");
static_assert(offsetof(can_frame, data) == offsetof(bus::CanFrame, data), "bus::CanFrame mirrors struct can_frame");

bool SocketCanPort::kernel_supports_can() {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  close(fd);
  return true;
}

Result<std::unique_ptr<SocketCanPort>> SocketCanPort::open(const std::string& interface) {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0)  // the kernel's configuration, not a passing state: no retry helps
    return make_error(Status::kInvalidArgument,
                      std::string("socket(PF_CAN): ") + std::strerror(errno) + " (this kernel has no SocketCAN)");
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {  // ENODEV: not there yet (an adapter plugged in later)
    Error e = make_error(errno == ENODEV ? Status::kUnavailable : Status::kInvalidArgument,
                         interface + ": " + std::strerror(errno));
    close(fd);
    return e;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    Error e = make_error(Status::kIoError, "bind " + interface + ": " + std::strerror(errno));
    close(fd);
    return e;
  }
  const can_err_mask_t errors = CAN_ERR_MASK;  // every error class, bus-off included
  setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof(errors));
  const int on = 1;
  setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on));
  return std::unique_ptr<SocketCanPort>(new SocketCanPort(fd, interface));
}

SocketCanPort::~SocketCanPort() {
  if (fd_ >= 0) close(fd_);
}

bool SocketCanPort::set_filters(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& id_mask) {
  std::vector<can_filter> f;
  for (const auto& [id, mask] : id_mask) f.push_back(can_filter{id, mask});
  return setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, f.data(),
                    static_cast<socklen_t>(f.size() * sizeof(can_filter))) == 0;
}

void SocketCanPort::flush() {
  while (!deferred_.empty()) {
    const ssize_t n = write(fd_, &deferred_.front(), sizeof(can_frame));
    if (n != static_cast<ssize_t>(sizeof(can_frame))) {
      if (errno == ENOBUFS || errno == EAGAIN) ++stats_.enobufs;
      return;  // still full: try again next cycle
    }
    bus::CanFrame sent;
    deferred_.pop(sent);
    ++stats_.sent;
  }
}

bool SocketCanPort::send(const bus::CanFrame& frame) {
  flush();
  if (deferred_.empty()) {
    const ssize_t n = write(fd_, &frame, sizeof(can_frame));
    if (n == static_cast<ssize_t>(sizeof(can_frame))) {
      ++stats_.sent;
      return true;
    }
    if (errno != ENOBUFS && errno != EAGAIN) return false;
    ++stats_.enobufs;
  }
  // Keep order: behind what is already waiting.
  if (!deferred_.push(frame)) {
    ++stats_.dropped;
    return false;
  }
  return true;
}

int SocketCanPort::receive(bus::FrameBuffer& out) {
  flush();
  int count = 0;
  while (out.count < bus::kMaxFramesPerCycle) {
    bus::CanFrame f;
    char control[CMSG_SPACE(sizeof(timespec))];
    iovec iov{&f, sizeof(can_frame)};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n != static_cast<ssize_t>(sizeof(can_frame))) break;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        stats_.last_rx_timestamp_ns = static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + ts.tv_nsec;
      }
    }
    if (f.can_id & CAN_ERR_FLAG) {
      ++stats_.error_frames;
      if (f.can_id & CAN_ERR_BUSOFF) stats_.bus_off = true;
    }
    ++stats_.received;
    out.push(f);
    ++count;
  }
  return count;
}

bool SocketCanPort::wait_readable(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  return poll(&p, 1, timeout_ms) > 0 && (p.revents & POLLIN);
}

}  // namespace cdpr::host
