// The one control cycle, as winch-controller, the host simulation, cdpr-drives' tests, the test rig,
// example 04, the no-heap test and the benchmarks run it:
//   receive what came since the last cycle → process (the WinchController, or a bare DriveMaster) →
//   on a fault new in this step, drop the frames still queued from earlier cycles (stale; the quick
//   stop just produced is not) → send → whatever is behind the port (simulated drives, the plant)
//   runs up to `now`.
// No heap, no lock; the frame buffers are the caller's (kept between cycles, for inspection).
#pragma once

#include <cstdint>

#include "cdpr/bus/can_frame.hpp"
#include "cdpr/bus/drive_master.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/host/can/can_port.hpp"

namespace cdpr::host {

// `rx`, `tx`: the frames received before the step and sent after it. The step's status.
Status run_bus_cycle(control::WinchController& controller, CanPort& port, std::uint64_t now_us, bus::FrameBuffer& rx,
                     bus::FrameBuffer& tx);
// The master alone (no trajectory): the same cycle, the same rule on a fault.
Status run_bus_cycle(bus::DriveMaster& master, CanPort& port, std::uint64_t now_us, bus::FrameBuffer& rx,
                     bus::FrameBuffer& tx);

// The same, then `behind(now_us)`: what is behind the port (simulated drives, the plant).
template <class Cycled, class Behind>
Status run_bus_cycle(Cycled& cycled, CanPort& port, std::uint64_t now_us, bus::FrameBuffer& rx, bus::FrameBuffer& tx,
                     Behind&& behind) {
  const Status st = run_bus_cycle(cycled, port, now_us, rx, tx);
  behind(now_us);
  return st;
}

}  // namespace cdpr::host
