// One CiA 402 drive as the master sees it: what its TPDOs report (statusword, position), the
// controlword it was last sent, its CSP target, the enable sequence from its actual position (no
// jump on enable) and the following-error window.
#pragma once

#include <cstdint>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/cia402.hpp"
#include "cdpr/bus/master_config.hpp"
#include "cdpr/bus/master_context.hpp"

namespace cdpr::bus {

struct DriveStatus {
  DriveState state = DriveState::kUnknown;
  std::uint16_t statusword = 0;
  std::int32_t actual_counts = 0;
  std::int32_t target_counts = 0;
  bool position_known = false;
  bool statusword_known = false;  // (packed) a TPDO2 has arrived since the enable sequence began
  int missed_tpdos = 0;
  std::int16_t torque_permille = 0;  // 0x6077 when TPDO1 carries it (MasterConfig::torque)
};

class Cia402Drive {
 public:
  void configure(const DriveConfig& config, bool packed, std::uint32_t sync_period_us);
  // Before a bring-up: nothing known.
  void reset() { status_ = DriveStatus{}; }
  std::uint8_t node() const { return node_; }
  const WinchMap& winch() const { return winch_; }
  const DriveStatus& status() const { return status_; }
  std::uint16_t controlword() const { return controlword_; }

  // The values of a TPDO decoded with mapping `m`; `on_sync` for TPDO1 (the SYNC-driven one, whose
  // arrival also clears the missed count). True when the statusword reports a fault.
  bool on_tpdo(const PdoMapping& m, const std::uint32_t* values, bool on_sync);
  // The enable sequence begins afresh: the position counts again once a TPDO reports it.
  void begin_enable() {
    status_.position_known = false;
    status_.missed_tpdos = 0;
  }
  // One SYNC without a TPDO since the last: true when more than `max` in a row.
  bool miss_tpdo(int max) { return ++status_.missed_tpdos > max; }
  // One SYNC of the enable sequence: true when the drive is in operation enabled; otherwise its
  // target follows its actual position and it is sent the next controlword towards it.
  bool enable_step(MasterContext& master);
  // kFollowingError for `drive` when |target − actual| exceeds the window (counts as the detail).
  void check_following(int drive, MasterContext& master) const;
  // After a fault: a fault reset for a faulted drive, disable voltage for the others, then the
  // enable sequence again.
  void reset_fault(MasterContext& master);
  void send_controlword(MasterContext& master, std::uint16_t cw);
  void set_target(std::int32_t counts) { status_.target_counts = counts; }

 private:
  WinchMap winch_;
  std::uint8_t node_ = 0;
  bool packed_ = false;
  std::int64_t following_window_ = 0;  // counts: following_window_counts at the SYNC period
  std::uint16_t controlword_ = 0;
  DriveStatus status_;
};

}  // namespace cdpr::bus
