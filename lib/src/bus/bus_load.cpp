#include "cdpr/bus/bus_load.hpp"

#include <cmath>

namespace cdpr::bus {

int worst_case_frame_bits(int s) {
  return 47 + 8 * s + (33 + 8 * s) / 4;
}

BusLoad bus_load(const BusConfig& c, double budget) {
  BusLoad out;
  int bits = worst_case_frame_bits(0);  // SYNC
  const int torque = c.torque ? 2 : 0;  // 0x6077 in TPDO1
  if (c.packed) {
    bits += ((c.drives + 1) / 2) * worst_case_frame_bits(8) + c.drives * worst_case_frame_bits(4 + torque);
  } else {
    bits += c.drives * (worst_case_frame_bits(4) + worst_case_frame_bits(6 + torque));
  }
  out.bits_per_cycle = bits;
  const double heartbeat_bits = (c.drives * c.heartbeat_hz + c.master_heartbeat_hz) * worst_case_frame_bits(1);
  out.load = (bits * c.sync_rate_hz + heartbeat_bits) / c.bitrate;
  out.max_rate_hz = std::fmax(0.0, (budget * c.bitrate - heartbeat_bits) / bits);
  return out;
}

Status check_bus_load(const BusConfig& c, BusLoad& load, double budget) {
  if (c.drives < 1 || !(c.sync_rate_hz > 0.0) || !(c.bitrate > 0.0) || !(budget > 0.0 && budget <= 1.0))
    return Status::kInvalidArgument;
  load = bus_load(c, budget);
  return load.load <= budget ? Status::kOk : Status::kBusOverload;
}

}  // namespace cdpr::bus
