// A virtual CiA 402 servo drive that speaks CANopen on any port: NMT, an SDO server for the objects
// of its table (virtual_drive_objects.hpp: the objects of its EDS, with their access and sizes), PDOs as mapped
// (encoded and decoded with lib's PDO codec), SYNC-triggered TPDOs, heartbeat producer and consumer (0x1016: the
// master's heartbeat, its loss handled as 0x6007 says), the power state machine and cyclic synchronous position as
// drives do it: each SYNC's target is reached by linear interpolation over the interpolation period (0x60C2, one period
// late), which a position loop follows (a first-order lag, none by default) within a speed limit; with fault injection.
// Fixed-size state: process() allocates nothing. (Following the target staircase itself would step a stiff cable by v·T
// every period; a 4 ms first-order follower instead lags by millimetres. Both showed in the elastic plant.)
#pragma once

#include <cstdint>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/cia402.hpp"
#include "cdpr/bus/drive_master.hpp"  // FrameBuffer

namespace cdpr::host {

struct VirtualDriveConfig {
  std::uint8_t node = 1;
  std::int32_t initial_counts = 0;
  double max_counts_per_s = 2.0e6;  // rate limit of the position
  double time_constant_s = 0.0;     // the position loop's first-order lag behind the interpolated command
};

// The CANopen emergency code a drive sends when the heartbeat it consumes stops (CiA 301: 0x8130,
// "life guard error or heartbeat error").
inline constexpr std::uint16_t kEmcyHeartbeatLost = 0x8130;

class VirtualDrive {
 public:
  explicit VirtualDrive(const VirtualDriveConfig& config);
  // One cycle at `now_us`: handles `rx`, moves the motor, appends what the drive sends to `tx`.
  void process(std::uint64_t now_us, const bus::CanFrame* rx, int rx_count, bus::FrameBuffer& tx);

  // Fault injection.
  void inject_emergency(std::uint16_t code) { pending_emcy_ = code; }
  void stop_heartbeat(bool stop) { heartbeat_stopped_ = stop; }
  void reboot() { reboot_pending_ = true; }
  void refuse_transitions(bool refuse) { refuse_ = refuse; }
  void freeze_position(bool freeze) { frozen_ = freeze; }  // produces a following error
  void silence_tpdo(bool silent) { tpdo_silent_ = silent; }
  void enter_fault() { state_ = bus::DriveState::kFault; }

  bus::DriveState state() const { return state_; }
  double command_counts(std::uint64_t now_us) const;  // the interpolated CSP command at now
  bus::NmtState nmt() const { return nmt_; }
  std::int32_t position() const { return static_cast<std::int32_t>(position_); }
  double position_counts() const { return position_; }  // not rounded: what the motor shaft does
  std::int32_t target() const { return target_; }
  std::uint16_t last_controlword() const { return controlword_; }
  int quick_stops_received() const { return quick_stops_; }
  int master_heartbeats_lost() const { return master_lost_; }         // consumer timeouts seen
  std::uint32_t heartbeat_consumer() const { return od(0x1016, 1); }  // node << 16 | ms, 0 if none
  int dropped_frames() const { return dropped_; }                     // tx buffer full

 private:
  struct Pdo {
    std::uint32_t cob = 0;
    bool enabled = false;
    std::uint32_t type = 0;  // 1..240: every n-th SYNC; 254/255: on change
    bus::PdoMapping mapping;
  };
  static constexpr int kObjects = 96;  // object dictionary entries written by SDO
  struct Entry {
    std::uint32_t key = 0;  // index << 8 | subindex
    std::uint32_t value = 0;
  };
  void refresh_pdos();  // after an SDO write to a PDO parameter
  Pdo pdo_from_od(bool transmit, int k) const;
  void send(const bus::CanFrame& f, bus::FrameBuffer& tx);
  void send_tpdo(const Pdo& p, bus::FrameBuffer& tx);
  void handle(const bus::CanFrame& f, std::uint64_t now, bus::FrameBuffer& tx);
  void supervise_master(std::uint64_t now, bus::FrameBuffer& tx);
  std::uint32_t od(std::uint16_t index, std::uint8_t sub) const;
  bus::SdoResponse serve_sdo(const bus::SdoRequest& req);
  std::uint32_t check_mapping(std::uint16_t map, std::uint32_t count) const;
  bool write_od(std::uint16_t index, std::uint8_t sub, std::uint32_t value);

  VirtualDriveConfig config_;
  bus::NmtState nmt_ = bus::NmtState::kPreOperational;
  bus::DriveState state_ = bus::DriveState::kSwitchOnDisabled;
  Entry od_[kObjects];
  int od_count_ = 0;
  Pdo rpdo_[2], tpdo_[2];
  double position_ = 0.0;
  std::int32_t target_ = 0, pending_target_ = 0;
  double from_ = 0.0;                          // where the interpolation towards target_ began
  std::uint64_t sync_us_ = 0, period_us_ = 0;  // the last SYNC, the interpolation period
  std::uint16_t controlword_ = 0;
  std::uint64_t last_us_ = 0, next_heartbeat_us_ = 0;
  std::uint64_t master_seen_us_ = 0;  // the consumed heartbeat's last arrival
  bool consuming_ = false;            // a master heartbeat arrived since the consumer was armed
  bool boot_pending_ = true, reboot_pending_ = false, heartbeat_stopped_ = false, refuse_ = false, frozen_ = false,
       tpdo_silent_ = false;
  int pending_emcy_ = -1;
  std::uint16_t last_sent_statusword_ = 0xFFFF;
  bool was_operational_ = false;
  int quick_stops_ = 0;
  int master_lost_ = 0;
  int dropped_ = 0;
};

}  // namespace cdpr::host
