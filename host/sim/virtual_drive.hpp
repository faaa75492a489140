// A virtual CiA 402 servo drive that speaks CANopen on any port: NMT, an SDO server for the objects
// the master configures, PDOs as mapped, SYNC-triggered TPDO, heartbeat, the power state machine and
// CSP following with a rate-limited first-order response; with fault injection.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/cia402.hpp"

namespace cdpr::host {

struct VirtualDriveConfig {
  std::uint8_t node = 1;
  std::int32_t initial_counts = 0;
  double max_counts_per_s = 2.0e6;  // rate limit of the position
  double time_constant_s = 0.004;   // first-order following
};

class VirtualDrive {
 public:
  explicit VirtualDrive(const VirtualDriveConfig& config);
  void process(std::uint64_t now_us, const std::vector<bus::CanFrame>& rx, std::vector<bus::CanFrame>& tx);

  // Fault injection.
  void inject_emergency(std::uint16_t code) { pending_emcy_ = code; }
  void stop_heartbeat(bool stop) { heartbeat_stopped_ = stop; }
  void reboot() { reboot_pending_ = true; }
  void refuse_transitions(bool refuse) { refuse_ = refuse; }
  void freeze_position(bool freeze) { frozen_ = freeze; }      // produces a following error
  void silence_tpdo(bool silent) { tpdo_silent_ = silent; }
  void enter_fault() { state_ = bus::DriveState::kFault; }

  bus::DriveState state() const { return state_; }
  bus::NmtState nmt() const { return nmt_; }
  std::int32_t position() const { return static_cast<std::int32_t>(position_); }
  std::int32_t target() const { return target_; }
  std::uint16_t last_controlword() const { return controlword_; }
  int quick_stops_received() const { return quick_stops_; }

 private:
  struct Pdo {
    std::uint32_t cob = 0;
    bool enabled = false;
    std::uint32_t type = 0;  // 1..240: every n-th SYNC; 254/255: on change
    int count = 0;
    std::uint32_t words[8] = {};  // index << 16 | sub << 8 | bits
    int bytes() const;
  };
  Pdo pdo(bool transmit, int k) const;  // as configured by SDO, else the factory default
  void send_tpdo(const Pdo& p, std::vector<bus::CanFrame>& tx);
  void handle(const bus::CanFrame& f, std::vector<bus::CanFrame>& tx);
  std::uint32_t od(std::uint16_t index, std::uint8_t sub) const;
  bool has(std::uint16_t index, std::uint8_t sub) const { return od_.count((std::uint32_t{index} << 8) | sub) > 0; }

  VirtualDriveConfig config_;
  bus::NmtState nmt_ = bus::NmtState::kPreOperational;
  bus::DriveState state_ = bus::DriveState::kSwitchOnDisabled;
  std::map<std::uint32_t, std::uint32_t> od_;
  double position_ = 0.0;
  std::int32_t target_ = 0, pending_target_ = 0;
  std::uint16_t controlword_ = 0;
  std::uint64_t last_us_ = 0, next_heartbeat_us_ = 0;
  bool boot_pending_ = true, reboot_pending_ = false, heartbeat_stopped_ = false, refuse_ = false, frozen_ = false,
       tpdo_silent_ = false;
  int pending_emcy_ = -1;
  std::uint16_t last_sent_statusword_ = 0xFFFF;
  bool was_operational_ = false;
  int quick_stops_ = 0;
};

}  // namespace cdpr::host
