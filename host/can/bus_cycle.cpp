#include "cdpr/host/can/bus_cycle.hpp"

namespace cdpr::host {

Status run_bus_cycle(control::WinchController& controller, CanPort& port, std::uint64_t now_us, bus::FrameBuffer& rx,
                     bus::FrameBuffer& tx) {
  rx.clear();
  port.receive(rx);
  tx.clear();
  const control::ControllerState before = controller.state();
  const Status st = controller.process(now_us, rx.frames, rx.count, tx);
  // A fault in this step: frames still queued from earlier cycles are stale; the quick stop is not.
  if (controller.state() == control::ControllerState::kFault && before != control::ControllerState::kFault)
    port.discard_pending();
  for (int k = 0; k < tx.count; ++k) port.send(tx.frames[k]);
  return st;
}

}  // namespace cdpr::host
