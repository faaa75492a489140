#include "cdpr/host/can/bus_cycle.hpp"

namespace cdpr::host {
namespace {

// The cycle once for both: `faulted()` says whether the object is in its fault state.
template <class Cycled, class Faulted>
Status cycle(Cycled& cycled, Faulted faulted, CanPort& port, std::uint64_t now_us, bus::FrameBuffer& rx,
             bus::FrameBuffer& tx) {
  rx.clear();
  port.receive(rx);
  tx.clear();
  const bool before = faulted();
  const Status st = cycled.process(now_us, rx.frames, rx.count, tx);
  // A fault in this step: frames still queued from earlier cycles are stale; the quick stop is not.
  if (faulted() && !before) port.discard_pending();
  for (int k = 0; k < tx.count; ++k) port.send(tx.frames[k]);
  return st;
}

}  // namespace

Status run_bus_cycle(control::WinchController& controller, CanPort& port, std::uint64_t now_us, bus::FrameBuffer& rx,
                     bus::FrameBuffer& tx) {
  return cycle(
      controller, [&] { return controller.state() == control::ControllerState::kFault; }, port, now_us, rx, tx);
}

Status run_bus_cycle(bus::DriveMaster& master, CanPort& port, std::uint64_t now_us, bus::FrameBuffer& rx,
                     bus::FrameBuffer& tx) {
  return cycle(
      master, [&] { return master.state() == bus::MasterState::kFault; }, port, now_us, rx, tx);
}

}  // namespace cdpr::host
