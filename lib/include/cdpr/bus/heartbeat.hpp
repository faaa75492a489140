// CiA 301 heartbeats: the master's own producer (the drives' consumers fault when it stops: the
// winches stop when the controller dies) and one consumer per drive (the drive's silence is a fault).
#pragma once

#include <cstdint>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/master_context.hpp"

namespace cdpr::bus {

class HeartbeatProducer {
 public:
  void configure(std::uint8_t node, std::uint16_t period_ms) {
    node_ = node;
    period_us_ = period_ms * 1000ull;
  }
  // The first heartbeat goes out at the next process().
  void start(std::uint64_t now) { next_us_ = now; }
  // Sends `state` when a period has passed; missed periods are skipped, not made up.
  void process(std::uint64_t now, NmtState state, MasterContext& master);

 private:
  std::uint8_t node_ = 0;
  std::uint64_t period_us_ = 0;
  std::uint64_t next_us_ = 0;
};

class HeartbeatConsumer {
 public:
  // Before a bring-up: nothing heard, not booted.
  void reset() {
    last_us_ = 0;
    booted_ = false;
  }
  // Supervision (re)starts now, as if a heartbeat had just arrived.
  void restart(std::uint64_t now) { last_us_ = now; }
  // A heartbeat of the drive: true when it announces a boot-up.
  bool on_heartbeat(NmtState state, std::uint64_t now) {
    last_us_ = now;
    return state == NmtState::kBootUp;
  }
  void set_booted() { booted_ = true; }
  bool booted() const { return booted_; }
  std::uint64_t last_us() const { return last_us_; }
  // kHeartbeatTimeout for `drive` (the silence in µs as the detail) when silent longer than `timeout_us`.
  void process(std::uint64_t now, std::uint32_t timeout_us, int drive, MasterContext& master) const;

 private:
  std::uint64_t last_us_ = 0;
  bool booted_ = false;
};

// The SYNC producer: one SYNC in each cycle of the master, after that cycle's PDOs. The master runs
// once per control period and the program's clock keeps the period (a stall longer than a period
// is dropped there, runner.cpp), so the SYNC follows the cycle. A schedule of its own ("due a period
// after the last") lost targets: started in a late cycle, it ran out of phase with the cycle, and
// every later cycle that woke less late, or the cycle that follows a late one, sent its targets
// without a SYNC, to be overwritten unseen (found by python-canopen drives in a VM: the master's
// CSV held setpoints that never reached the bus).
class SyncProducer {
 public:
  void send(MasterContext& master);
};

}  // namespace cdpr::bus
