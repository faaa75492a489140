#include "cdpr/bus/master_context.hpp"

namespace cdpr::bus {

const char* master_state_name(MasterState s) {
  switch (s) {
    case MasterState::kIdle:
      return "idle";
    case MasterState::kBooting:
      return "booting";
    case MasterState::kConfiguring:
      return "configuring";
    case MasterState::kEnabling:
      return "enabling";
    case MasterState::kOperational:
      return "operational";
    case MasterState::kFault:
      return "fault";
    case MasterState::kStopped:
      return "stopped";
  }
  return "?";
}

const char* fault_cause_name(FaultCause c) {
  switch (c) {
    case FaultCause::kNone:
      return "none";
    case FaultCause::kEmergency:
      return "emergency message";
    case FaultCause::kStatuswordFault:
      return "statusword reports a fault";
    case FaultCause::kHeartbeatTimeout:
      return "heartbeat timeout";
    case FaultCause::kUnexpectedBootUp:
      return "unexpected boot-up";
    case FaultCause::kFollowingError:
      return "following error";
    case FaultCause::kMissedTpdo:
      return "missed TPDOs";
    case FaultCause::kSdoAbort:
      return "SDO abort";
    case FaultCause::kSdoTimeout:
      return "SDO timeout";
    case FaultCause::kBootTimeout:
      return "no boot-up";
    case FaultCause::kEnableTimeout:
      return "enable timeout";
    case FaultCause::kTxOverflow:
      return "transmit buffer overflow";
    case FaultCause::kBusOff:
      return "bus off";
    case FaultCause::kControllerStop:
      return "stopped by the controller";
  }
  return "?";
}

void MasterContext::reset() {
  state_ = MasterState::kIdle;
  fault_ = Fault{};
  counters_ = MasterCounters{};
  quick_stop_pending_ = false;
}

bool MasterContext::send(const CanFrame& f) {
  if (tx_ != nullptr && tx_->push(f)) return true;
  raise(FaultCause::kTxOverflow, -1, static_cast<std::uint32_t>(tx_ != nullptr ? tx_->count : 0));
  return false;
}

void MasterContext::raise(FaultCause cause, int drive, std::uint32_t detail) {
  if (state_ == MasterState::kFault) return;  // the first cause is the one latched
  fault_ = Fault{cause, drive, detail, now_us_};
  quick_stop_pending_ = true;
  enter(MasterState::kFault);
}

void MasterContext::enter(MasterState s) {
  if (s != state_) ++counters_.transitions;
  state_ = s;
  state_since_us_ = now_us_;
}

}  // namespace cdpr::bus
