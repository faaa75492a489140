// What the parts of the cyclic master share (drive_master.hpp composes them): the cycle's outgoing
// frames, the master's state and the one latched fault, the counters. A part sends through send()
// and reports a failure through raise(), both taking effect at once, in the order they are called.
#pragma once

#include <cstdint>

#include "cdpr/bus/can_frame.hpp"

namespace cdpr::bus {

inline constexpr int kMaxFramesPerCycle = 64;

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
  kBusOff,          // an error frame reporting bus-off (SocketCAN error class 0x40)
  kControllerStop,  // quick_stop(): the controller stopped the drives (its detail says why)
};

struct Fault {
  FaultCause cause = FaultCause::kNone;
  int drive = -1;            // index into MasterConfig::drive
  std::uint32_t detail = 0;  // EMCY error code, SDO abort code, following error, ...
  std::uint64_t time_us = 0;
};

const char* master_state_name(MasterState s);
const char* fault_cause_name(FaultCause c);

struct MasterCounters {
  std::uint32_t ignored_frames = 0;  // malformed, unknown COB-ID, foreign node, wrong length
  std::uint32_t error_frames = 0;    // controller/bus error frames
  std::uint32_t unexpected_sdo = 0;  // out-of-sequence or unsolicited SDO responses
  std::uint32_t syncs = 0;
  std::uint32_t transitions = 0;  // state changes of the master (for logging)
};

class MasterContext {
 public:
  // A new configuration: idle, no fault, counters at zero (the clocks keep their last values).
  void reset();
  // The cycle begins: its time and where its frames go.
  void begin_cycle(std::uint64_t now_us, FrameBuffer* tx) {
    now_us_ = now_us;
    tx_ = tx;
  }
  std::uint64_t now() const { return now_us_; }
  // Queues a frame; a full buffer is itself a fault (kTxOverflow).
  bool send(const CanFrame& f);
  // Latches the first fault (later ones are dropped until the reset) and asks for a quick stop of
  // every drive in this cycle.
  void raise(FaultCause cause, int drive, std::uint32_t detail);
  void enter(MasterState s);
  MasterState state() const { return state_; }
  bool in(MasterState a, MasterState b) const { return state_ == a || state_ == b; }
  std::uint64_t state_since() const { return state_since_us_; }
  const Fault& fault() const { return fault_; }
  void clear_fault() { fault_ = Fault{}; }
  // The quick stop asked for by raise(), taken (cleared) by whoever sends it.
  bool take_quick_stop() {
    const bool pending = quick_stop_pending_;
    quick_stop_pending_ = false;
    return pending;
  }
  MasterCounters& counters() { return counters_; }
  const MasterCounters& counters() const { return counters_; }

 private:
  MasterState state_ = MasterState::kIdle;
  Fault fault_;
  MasterCounters counters_;
  std::uint64_t now_us_ = 0;
  std::uint64_t state_since_us_ = 0;
  bool quick_stop_pending_ = false;
  FrameBuffer* tx_ = nullptr;
};

}  // namespace cdpr::bus
