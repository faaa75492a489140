// The cyclic CANopen master of the winch drives (CiA 402, cyclic synchronous position mode).
// CANopenNode style: init(config), then process(now, received frames) → frames to send, every
// cycle; time comes in, nothing reads a clock, no heap, bounded work per call.
//
// Bring-up: NMT reset communication, wait for every boot-up; per drive by expedited SDO: mode 8
// (CSP), interpolation period 0x60C2 = the SYNC period, RPDO1 = target position (0x607A, on SYNC),
// RPDO2 = controlword (0x6040, on change), TPDO1 = statusword + position actual (on every SYNC),
// heartbeat producer, heartbeat consumer of the master (0x1016) with "fault" on its loss (0x6007);
// NMT start; SYNC starts; each target is set to the drive's actual position before the enable
// sequence (no jump on enable), then shutdown → switch on → enable operation. Then CSP targets every
// SYNC, statusword and position read back. The master produces its own heartbeat from the start, so
// the drives stop (fault, with their quick-stop reaction) when the controller dies.
// Supervision: an EMCY, a statusword fault, a heartbeat timeout, an unexpected boot-up, a
// following error or missed TPDOs quick-stop every drive in the same cycle and latch a fault naming
// the drive and the cause, until reset_fault(); quick_stop() does the same on the controller's word.
// Speed and acceleration limits are the controller's (control/step_supervisor.hpp): the master
// converts lengths to counts.
#pragma once

#include <cstdint>

#include "cdpr/bus/can_frame.hpp"
#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/cia402.hpp"
#include "cdpr/bus/winch_map.hpp"
#include "cdpr/status.hpp"

namespace cdpr::bus {

inline constexpr int kMaxDrives = 8;
inline constexpr int kMaxFramesPerCycle = 64;
inline constexpr int kMaxConfigSdos = 32;

struct FrameBuffer {
  CanFrame frames[kMaxFramesPerCycle];
  int count = 0;
  bool push(const CanFrame& f) {
    if (count >= kMaxFramesPerCycle) return false;
    frames[count++] = f;
    return true;
  }
  void clear() { count = 0; }
};

struct DriveConfig {
  WinchMap winch;  // its params.following_error (m) is the window, in counts through the map
};

struct MasterConfig {
  int drives = 0;
  DriveConfig drive[kMaxDrives];
  std::uint32_t sync_period_us = 1000;
  std::uint16_t heartbeat_period_ms = 50;    // drive producer period
  std::uint8_t master_node_id = 0x7F;        // the master's heartbeat COB-ID is 0x700 + this
  std::uint16_t master_heartbeat_ms = 50;    // the master's own heartbeat period
  // Each drive's consumer time for the master's heartbeat (0x1016): silent this long, the drive
  // faults (0x6007 = 1, its fault reaction stops the motor). 0: not configured (not recommended).
  std::uint16_t drive_consumer_ms = 200;
  std::uint32_t heartbeat_timeout_us = 200000;
  std::uint32_t boot_timeout_us = 2000000;
  std::uint32_t sdo_timeout_us = 100000;
  std::uint32_t enable_timeout_us = 1000000;
  int max_missed_tpdos = 3;                  // consecutive SYNCs without a TPDO from a drive
  // The bus-load remedy (bus_load.hpp "packed"): two drives' 4-byte targets share one 8-byte RPDO
  // (each maps its half, the other half as dummy 0x0007), and lean TPDOs: position only on SYNC
  // (TPDO1, 4 bytes), statusword on change (TPDO2).
  bool packed = false;
};

inline constexpr std::uint16_t kDummyUnsigned32 = 0x0007;  // CiA 301 dummy mapping entry

enum class MasterState { kIdle, kBooting, kConfiguring, kEnabling, kOperational, kFault, kStopped };

enum class FaultCause {
  kNone,
  kEmergency,
  kStatuswordFault,
  kHeartbeatTimeout,
  kUnexpectedBootUp,
  kFollowingError,
  kMissedTpdo,
  kSdoAbort,
  kSdoTimeout,
  kBootTimeout,
  kEnableTimeout,
  kTxOverflow,
  kBusOff,                   // an error frame reporting bus-off (SocketCAN error class 0x40)
  kControllerStop,           // quick_stop(): the controller stopped the drives (its detail says why)
};

struct Fault {
  FaultCause cause = FaultCause::kNone;
  int drive = -1;             // index into MasterConfig::drive
  std::uint32_t detail = 0;   // EMCY error code, SDO abort code, following error, ...
  std::uint64_t time_us = 0;
};

const char* master_state_name(MasterState s);
const char* fault_cause_name(FaultCause c);

struct DriveStatus {
  DriveState state = DriveState::kUnknown;
  std::uint16_t statusword = 0;
  std::int32_t actual_counts = 0;
  std::int32_t target_counts = 0;
  bool position_known = false;
  bool statusword_known = false;  // (packed) a TPDO2 has arrived since the enable sequence began
  std::uint64_t last_heartbeat_us = 0;
  int missed_tpdos = 0;
  bool booted = false;
};

struct MasterCounters {
  std::uint32_t ignored_frames = 0;   // malformed, unknown COB-ID, foreign node, wrong length
  std::uint32_t error_frames = 0;     // controller/bus error frames
  std::uint32_t unexpected_sdo = 0;   // out-of-sequence or unsolicited SDO responses
  std::uint32_t syncs = 0;
  std::uint32_t transitions = 0;      // state changes of the master (for logging)
};

class DriveMaster {
 public:
  Status init(const MasterConfig& config);
  // Starts the bring-up at the next process() call.
  Status start();
  // One cycle. `now_us` is monotonic; `rx` the frames received since the last call.
  Status process(std::uint64_t now_us, const CanFrame* rx, int rx_count, FrameBuffer& tx);
  // CSP targets (cable lengths, m) for the next SYNC: kWrongState while not operational, kNotFinite
  // or kOutOfRange for a length the counts cannot hold (the drives keep the previous targets).
  Status set_target_lengths(const double* lengths, int count);
  // Quick stop of every drive in the next process() call, latched as kControllerStop with `detail`.
  Status quick_stop(std::uint32_t detail);
  // Clears a latched fault: faulted drives get a fault reset, then the enable sequence runs again
  // with targets at the actual positions.
  Status reset_fault();
  // Disables every drive (controlword 0) and stops the nodes.
  Status shutdown();

  MasterState state() const { return state_; }
  const Fault& fault() const { return fault_; }
  const DriveStatus& drive(int i) const { return drives_[i]; }
  double actual_length(int i) const { return config_.drive[i].winch.to_length(drives_[i].actual_counts); }
  const MasterCounters& counters() const { return counters_; }

 private:
  struct Sdo {
    std::uint16_t index;
    std::uint8_t subindex;
    std::uint32_t value;
    std::uint8_t size;
  };
  void build_configuration(int i);
  PdoMapping rpdo1_mapping(int i) const;  // as the drive maps its RPDO1
  PdoMapping target_frame_mapping(int i) const;  // the target frame led by drive i, as the master packs it
  void handle(const CanFrame& f, std::uint64_t now);
  void raise(FaultCause cause, int drive, std::uint32_t detail, std::uint64_t now);
  void enter(MasterState s);
  int drive_of(std::uint8_t node) const;
  bool send(FrameBuffer& tx, const CanFrame& f);
  void send_controlword(FrameBuffer& tx, int i, std::uint16_t cw);
  void send_targets(FrameBuffer& tx);

  MasterConfig config_;
  MasterState state_ = MasterState::kIdle;
  Fault fault_;
  MasterCounters counters_;
  DriveStatus drives_[kMaxDrives];
  Sdo sdo_queue_[kMaxDrives][kMaxConfigSdos];
  int sdo_count_[kMaxDrives] = {};
  int sdo_next_[kMaxDrives] = {};
  bool sdo_waiting_[kMaxDrives] = {};
  std::uint64_t sdo_sent_us_[kMaxDrives] = {};
  std::uint16_t controlword_[kMaxDrives] = {};
  std::int64_t following_window_[kMaxDrives] = {};  // counts, from each winch's following_error (m)
  bool controlword_dirty_[kMaxDrives] = {};
  std::uint64_t state_since_us_ = 0;
  std::uint64_t next_sync_us_ = 0;
  std::uint64_t next_heartbeat_us_ = 0;
  PdoMapping tpdo1_, tpdo2_;  // the drives' TPDOs as configured (decoded with decode_pdo)
  std::uint64_t now_us_ = 0;
  bool started_ = false;
  bool pending_reset_ = false;
  bool pending_shutdown_ = false;
  bool quick_stop_pending_ = false;
};

}  // namespace cdpr::bus
