#include "cdpr/bus/cia402.hpp"

namespace cdpr::bus {

DriveState decode_statusword(std::uint16_t sw) {
  if ((sw & 0x4F) == 0x00) return DriveState::kNotReadyToSwitchOn;
  if ((sw & 0x4F) == 0x40) return DriveState::kSwitchOnDisabled;
  if ((sw & 0x6F) == 0x21) return DriveState::kReadyToSwitchOn;
  if ((sw & 0x6F) == 0x23) return DriveState::kSwitchedOn;
  if ((sw & 0x6F) == 0x27) return DriveState::kOperationEnabled;
  if ((sw & 0x6F) == 0x07) return DriveState::kQuickStopActive;
  if ((sw & 0x4F) == 0x0F) return DriveState::kFaultReactionActive;
  if ((sw & 0x4F) == 0x08) return DriveState::kFault;
  return DriveState::kUnknown;
}

const char* drive_state_name(DriveState s) {
  switch (s) {
    case DriveState::kNotReadyToSwitchOn:
      return "not ready to switch on";
    case DriveState::kSwitchOnDisabled:
      return "switch on disabled";
    case DriveState::kReadyToSwitchOn:
      return "ready to switch on";
    case DriveState::kSwitchedOn:
      return "switched on";
    case DriveState::kOperationEnabled:
      return "operation enabled";
    case DriveState::kQuickStopActive:
      return "quick stop active";
    case DriveState::kFaultReactionActive:
      return "fault reaction active";
    case DriveState::kFault:
      return "fault";
    case DriveState::kUnknown:
      return "unknown";
  }
  return "unknown";
}

std::uint16_t controlword_towards_enabled(DriveState s) {
  switch (s) {
    case DriveState::kSwitchOnDisabled:
      return controlword::kShutdown;
    case DriveState::kReadyToSwitchOn:
      return controlword::kSwitchOn;
    case DriveState::kSwitchedOn:
    case DriveState::kOperationEnabled:
      return controlword::kEnableOperation;
    case DriveState::kQuickStopActive:
      return controlword::kDisableVoltage;
    default:
      return controlword::kDisableVoltage;
  }
}

DriveState apply_controlword(DriveState s, std::uint16_t cw) {
  if (s == DriveState::kFault) return (cw & 0x80) ? DriveState::kSwitchOnDisabled : s;
  if (s == DriveState::kNotReadyToSwitchOn || s == DriveState::kFaultReactionActive) return s;
  const bool enable_voltage = cw & 0x02, quick_stop_off = cw & 0x04;  // bit 2 low = quick stop
  const std::uint16_t low = cw & 0x0F;
  if (!enable_voltage) return DriveState::kSwitchOnDisabled;
  if (!quick_stop_off) {
    return (s == DriveState::kOperationEnabled || s == DriveState::kQuickStopActive) ? DriveState::kQuickStopActive
                                                                                     : DriveState::kSwitchOnDisabled;
  }
  if (s == DriveState::kQuickStopActive) return s;       // leaves only by disable voltage
  if (low == 0x06) return DriveState::kReadyToSwitchOn;  // shutdown
  if (low == 0x07) {
    return (s == DriveState::kReadyToSwitchOn || s == DriveState::kSwitchedOn || s == DriveState::kOperationEnabled)
               ? DriveState::kSwitchedOn
               : s;
  }
  if (low == 0x0F) {
    if (s == DriveState::kSwitchedOn || s == DriveState::kOperationEnabled) return DriveState::kOperationEnabled;
    if (s == DriveState::kReadyToSwitchOn) return DriveState::kSwitchedOn;  // one transition per command
    return s;
  }
  return s;
}

std::uint16_t statusword_of(DriveState s) {
  switch (s) {
    case DriveState::kNotReadyToSwitchOn:
      return 0x0000;
    case DriveState::kSwitchOnDisabled:
      return 0x0040;
    case DriveState::kReadyToSwitchOn:
      return 0x0021;
    case DriveState::kSwitchedOn:
      return 0x0023;
    case DriveState::kOperationEnabled:
      return 0x0027;
    case DriveState::kQuickStopActive:
      return 0x0007;
    case DriveState::kFaultReactionActive:
      return 0x000F;
    case DriveState::kFault:
      return 0x0008;
    case DriveState::kUnknown:
      return 0x0000;
  }
  return 0;
}

}  // namespace cdpr::bus
