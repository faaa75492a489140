// winch-controller's own part over the runner (host/app): the bus (load check, SocketCAN or simulated
// drives), real time, the real-time clock, and the per-drive summary.
#pragma once

#include "cdpr/host/app/program_options.hpp"

namespace cdpr::host {

struct WinchOptions {
  bool no_realtime = false, packed = false;
  double bitrate = 1e6, budget = 0.70;
};

// The exit status: 0 clean; 1 a fault or a refusal at run time; 2 refused before any motion.
int run_winch_controller(const ProgramOptions& options, const WinchOptions& winch);

}  // namespace cdpr::host
