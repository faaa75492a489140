// winch-controller's own part over the runner (host/app): the bus (load check, SocketCAN or simulated
// drives), real time, the real-time clock, and the per-drive summary.
#pragma once

#include "cdpr/host/app/program_options.hpp"

namespace cdpr::host {

struct WinchOptions {
  bool no_realtime = false, packed = false;
  bool enable_on_start = false;  // enable the drives at start, without waiting for an ENABLE command
  int cpu = -1;                  // pin the control thread to this CPU (-1: no)
  double bitrate = 1e6, budget = 0.70;
};

// The exit status: 0 clean or a commanded shutdown; 1 a fault or a refusal at run time; 2 bad
// configuration (refused before any motion); 3 transient (the CAN interface or the network not up yet,
// after in-process retries).
int run_winch_controller(const ProgramOptions& options, const WinchOptions& winch);

}  // namespace cdpr::host
