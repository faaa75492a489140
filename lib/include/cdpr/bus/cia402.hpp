// The CiA 402 power state machine: statusword decoding into the eight states, and the controlword
// that moves a drive one step towards "operation enabled" (shutdown → switch on → enable).
#pragma once

#include <cstdint>

namespace cdpr::bus {

enum class DriveState {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};

namespace controlword {
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kFaultReset = 0x0080;
}  // namespace controlword

namespace object {  // the object dictionary entries the master uses
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kRatedTorque = 0x6076;   // mN·m, the motor's rated torque
inline constexpr std::uint16_t kTorqueActual = 0x6077;  // INTEGER16, per mille of 0x6076
inline constexpr std::uint16_t kTargetPosition = 0x607A;
inline constexpr std::uint16_t kInterpolationPeriod = 0x60C2;  // :01 value, :02 index (10^x s)
inline constexpr std::uint16_t kFollowingErrorWindow = 0x6065;
inline constexpr std::uint16_t kHeartbeatProducer = 0x1017;
inline constexpr std::uint16_t kRpdo1Communication = 0x1400;
inline constexpr std::uint16_t kRpdo1Mapping = 0x1600;
inline constexpr std::uint16_t kTpdo1Communication = 0x1800;
inline constexpr std::uint16_t kTpdo1Mapping = 0x1A00;
}  // namespace object

inline constexpr std::int8_t kModeCyclicSynchronousPosition = 8;

DriveState decode_statusword(std::uint16_t statusword);
const char* drive_state_name(DriveState s);

// The controlword for the next transition towards operation enabled (none from a fault: a fault
// needs an explicit reset).
std::uint16_t controlword_towards_enabled(DriveState s);

// The state a drive enters when it receives `controlword` in state `s` (the transitions of
// CiA 402 §6.3; used by the virtual drive). Fault reset takes effect on bit 7.
DriveState apply_controlword(DriveState s, std::uint16_t controlword);
std::uint16_t statusword_of(DriveState s);

}  // namespace cdpr::bus
