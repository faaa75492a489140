// CAN bus load of the cyclic traffic, with worst-case bit stuffing (11-bit identifiers):
//   bits(s data bytes) = 47 + 8s + ⌊(33 + 8s)/4⌋   (55 bits for SYNC, 95 for 4 bytes, 135 for 8).
// Per SYNC period: one SYNC, an RPDO with each drive's 4-byte target, a TPDO with each drive's
// statusword and position (6 bytes). "Packed": two drives' targets share one 8-byte RPDO (dummy
// mapping) and the TPDOs are lean (position only, 4 bytes; statusword on change).
#pragma once

#include "cdpr/status.hpp"

namespace cdpr::bus {

int worst_case_frame_bits(int data_bytes);

struct BusConfig {
  int drives = 4;
  double sync_rate_hz = 1000.0;
  double bitrate = 1e6;
  bool packed = false;
  double heartbeat_hz = 10.0;         // per drive, 1 byte
  double master_heartbeat_hz = 20.0;  // the master's own heartbeat (drives stop when it is lost)
  bool torque = false;                // TPDO1 also carries the torque actual (2 bytes)
};

struct BusLoad {
  int bits_per_cycle = 0;
  double load = 0.0;         // fraction of the bitrate
  double max_rate_hz = 0.0;  // the SYNC rate that fits the budget with this layout
};

BusLoad bus_load(const BusConfig& config, double budget);
// kBusOverload when the load exceeds the budget (default 70 %); `load.max_rate_hz` says which
// rate would fit, and trying `packed` is the remedy. kInvalidArgument for a meaningless config.
Status check_bus_load(const BusConfig& config, BusLoad& load, double budget = 0.70);

}  // namespace cdpr::bus
