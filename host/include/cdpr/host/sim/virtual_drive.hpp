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
#include <random>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/cia402.hpp"
#include "cdpr/bus/drive_master.hpp"  // FrameBuffer

namespace cdpr::host {

struct VirtualDriveConfig {
  std::uint8_t node = 1;
  std::int32_t initial_counts = 0;
  double max_counts_per_s = 2.0e6;  // rate limit of the position
  double time_constant_s = 0.0;     // the position loop's first-order lag behind the interpolated command
  // Torque sensing (0x6076/0x6077): the cable's tension at the motor is T·drum_radius/gear_ratio; the
  // motor turns 2π per counts_per_rev counts. Zero torque_per_newton: no load (0x6077 reads friction).
  double torque_per_newton = 0.0;                         // N·m at the motor per N of tension
  double counts_per_rev = 4096.0;                         // motor encoder counts per motor turn
  int length_sign = 1;                                    // +1: counts grow as the cable pays out (WinchParams::sign)
  double rated_torque = 2.0;                              // N·m (0x6076)
  double coulomb_friction = 0.0, viscous_friction = 0.0;  // N·m, N·m·s/rad at the motor
  double torque_noise = 0.0;                              // per mille of the rated torque, rms
};

// The CANopen emergency code a drive sends when the heartbeat it consumes stops (CiA 301: 0x8130,
// "life guard error or heartbeat error").
inline constexpr std::uint16_t kEmcyHeartbeatLost = 0x8130;
// ... and when, moving, its SYNCs and targets stop (CiA 301: 0x8250, "RPDO timeout"): after
// kSyncLossPeriods interpolation periods and at least kSyncLossUs (a loaded host's SYNC jitter is
// not a loss), extrapolating the last segment's speed meanwhile.
inline constexpr std::uint16_t kEmcyRpdoTimeout = 0x8250;
inline constexpr std::uint64_t kSyncLossPeriods = 10;
inline constexpr std::uint64_t kSyncLossUs = 20000;

// What the drive did by itself the last time it stopped without its master's targets: a quick stop
// (0x605A) or a fault reaction (0x605E), from the motor's speed then, on the quick-stop ramp 0x6085.
struct DriveReaction {
  bool happened = false;
  bool fault = false;               // the fault reaction (else the quick stop option)
  int option = 0;                   // the 0x605E or 0x605A value acted on
  std::uint64_t started_us = 0;     // when the reaction began
  std::uint64_t stopped_us = 0;     // when the motor stood still (0: still moving)
  double speed_counts_per_s = 0.0;  // the motor's speed when it began (signed)
  double distance_counts = 0.0;     // travelled from the start of the reaction to standstill
  double deceleration = 0.0;        // counts/s² used (0x6085; 0 for "disable at once")
};

class VirtualDrive {
 public:
  explicit VirtualDrive(const VirtualDriveConfig& config);
  // One cycle at `now_us`: handles `rx`, moves the motor, appends what the drive sends to `tx`.
  void process(std::uint64_t now_us, const bus::CanFrame* rx, int rx_count, bus::FrameBuffer& tx);

  // Fault injection.
  void inject_emergency(std::uint16_t code) { pending_emcy_ = code; }
  void stop_heartbeat(bool stop) { heartbeat_stopped_ = stop; }
  void reboot() { reboot_pending_ = true; }  // a power cycle: factory objects, boot-up, pre-operational
  void refuse_transitions(bool refuse) { refuse_ = refuse; }
  void freeze_position(bool freeze) { frozen_ = freeze; }  // produces a following error
  void silence_tpdo(bool silent) { tpdo_silent_ = silent; }
  void enter_fault() {
    state_ = bus::DriveState::kFault;
    velocity_ = 0.0;
  }

  bus::DriveState state() const { return state_; }
  double command_counts(std::uint64_t now_us) const;  // the interpolated CSP command at now
  bus::NmtState nmt() const { return nmt_; }
  std::int32_t position() const { return static_cast<std::int32_t>(position_); }
  double position_counts() const { return position_; }  // not rounded: what the motor shaft does
  std::int32_t target() const { return target_; }
  std::uint16_t last_controlword() const { return controlword_; }
  int quick_stops_received() const { return quick_stops_; }
  int master_heartbeats_lost() const { return master_lost_; }         // consumer timeouts seen
  int sync_losses() const { return sync_losses_; }                    // moving, the SYNCs stopped
  std::uint32_t heartbeat_consumer() const { return od(0x1016, 1); }  // node << 16 | ms, 0 if none
  int dropped_frames() const { return dropped_; }                     // tx buffer full
  double speed_counts_per_s() const { return velocity_; }             // the motor's, last cycle
  // The load: the cable's tension (N) from the plant, held by the motor from now on.
  void set_cable_tension(double newtons) { tension_ = newtons; }
  double sensed_tension() const { return sensed_tension_; }  // N: what the last 0x6077 was computed from
  // 0x6077 as the drive reports it: per mille of 0x6076, positive winding the cable in (holding it).
  std::int16_t torque_actual() const { return torque_reading(); }
  double motor_torque() const { return motor_torque_; }  // N·m, before the noise and the rounding
  const DriveReaction& last_reaction() const { return reaction_; }
  std::uint32_t object(std::uint16_t index, std::uint8_t sub) const { return od(index, sub); }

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
  bool addressed(std::uint32_t id) const;
  // The COB-IDs this drive consumes, one bit each of the 11-bit space: every frame on the bus is
  // offered to every drive (4 drives × ~10 frames a period), and most are another drive's.
  void refresh_filter();
  void handle(const bus::CanFrame& f, std::uint64_t now, bus::FrameBuffer& tx);
  void supervise_master(std::uint64_t now, bus::FrameBuffer& tx);
  void supervise_sync(std::uint64_t now, bus::FrameBuffer& tx);
  std::uint32_t od(std::uint16_t index, std::uint8_t sub) const;
  bus::SdoResponse serve_sdo(const bus::SdoRequest& req);
  std::uint32_t check_mapping(std::uint16_t map, std::uint32_t count) const;
  bool write_od(std::uint16_t index, std::uint8_t sub, std::uint32_t value);
  // The objects every cycle or frame reads, looked up once per write instead of per frame (the
  // dictionary is a linear table: 4 drives × every frame on the bus made it the simulation's
  // largest single cost).
  void refresh_cached_objects();
  void begin_fault(std::uint64_t now);       // the fault reaction 0x605E (fault reaction active)
  void begin_quick_stop(std::uint64_t now);  // the quick stop option 0x605A (quick stop active)
  void react(std::uint64_t now, double dt);  // one step of the ramp, then the state it ends in

  VirtualDriveConfig config_;
  bus::NmtState nmt_ = bus::NmtState::kPreOperational;
  bus::DriveState state_ = bus::DriveState::kSwitchOnDisabled;
  Entry od_[kObjects];
  int od_count_ = 0;
  struct CachedObjects {
    std::uint32_t sync_cob = 0, heartbeat_consumer = 0, heartbeat_producer_ms = 0;
    std::uint64_t interpolation_us = 0;  // 0x60C2 as µs (0: not set)
  } cached_;
  Pdo rpdo_[2], tpdo_[2];
  std::uint32_t filter_[2048 / 32] = {};
  double position_ = 0.0;
  double velocity_ = 0.0;       // counts/s, of the last step
  double segment_speed_ = 0.0;  // counts/s of the last SYNC's interpolation segment
  DriveReaction reaction_;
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
  double tension_ = 0.0, sensed_tension_ = 0.0, motor_torque_ = 0.0;
  // The cycle's 0x6077 reading is sampled (noise drawn, rounded) when first observed: by a TPDO, an
  // SDO upload or torque_actual(). Drawing it every cycle, mapped or not, cost a simulated period
  // about 5 % of its instructions; a reading nobody takes needs no noise.
  mutable std::int16_t torque_permille_ = 0;
  mutable bool torque_sampled_ = false;
  mutable std::mt19937 noise_;  // seeded by the node: every run the same
  mutable std::normal_distribution<double> gauss_{0.0, 1.0};
  void sense_torque();
  std::int16_t torque_reading() const;
  bool was_operational_ = false;
  int quick_stops_ = 0;
  int master_lost_ = 0;
  int sync_losses_ = 0;
  int dropped_ = 0;
};

}  // namespace cdpr::host
