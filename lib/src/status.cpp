#include "cdpr/status.hpp"

namespace cdpr {

const char* status_name(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidRobot:
      return "kInvalidRobot";
    case Status::kInvalidArgument:
      return "kInvalidArgument";
    case Status::kNotFinite:
      return "kNotFinite";
    case Status::kAttachmentInsidePulley:
      return "kAttachmentInsidePulley";
    case Status::kSingular:
      return "kSingular";
    case Status::kNoConvergence:
      return "kNoConvergence";
    case Status::kSlackCable:
      return "kSlackCable";
    case Status::kUnstable:
      return "kUnstable";
    case Status::kEigenFailure:
      return "kEigenFailure";
    case Status::kWrongState:
      return "kWrongState";
    case Status::kSpeedLimit:
      return "kSpeedLimit";
    case Status::kAccelerationLimit:
      return "kAccelerationLimit";
    case Status::kBusOverload:
      return "kBusOverload";
    case Status::kCapacityExceeded:
      return "kCapacityExceeded";
    case Status::kOutOfRange:
      return "kOutOfRange";
    case Status::kTimeJump:
      return "kTimeJump";
    case Status::kStartMismatch:
      return "kStartMismatch";
    case Status::kRefused:
      return "kRefused";
    case Status::kFault:
      return "kFault";
    case Status::kWinchMismatch:
      return "kWinchMismatch";
    case Status::kDiverged:
      return "kDiverged";
    case Status::kUnstableZeroDynamics:
      return "kUnstableZeroDynamics";
    case Status::kUnavailable:
      return "kUnavailable";
    case Status::kIoError:
      return "kIoError";
    case Status::kFollowingError:
      return "kFollowingError";
  }
  return "kUnknown";
}

const char* status_message(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidRobot:
      return "the robot description is invalid";
    case Status::kInvalidArgument:
      return "an argument is out of range";
    case Status::kNotFinite:
      return "an input is NaN or infinite";
    case Status::kAttachmentInsidePulley:
      return "a cable attachment lies inside its pulley: the pose is unreachable";
    case Status::kSingular:
      return "the kinematic Jacobian is singular at this pose";
    case Status::kNoConvergence:
      return "the iteration did not converge within its bound";
    case Status::kSlackCable:
      return "a cable would be slack (tension <= 0): no equilibrium with all cables taut";
    case Status::kUnstable:
      return "the equilibrium is unstable";
    case Status::kEigenFailure:
      return "the eigenvalue solver did not converge";
    case Status::kWrongState:
      return "the command cannot be taken in the current state";
    case Status::kSpeedLimit:
      return "a cable would exceed the winch's speed limit";
    case Status::kAccelerationLimit:
      return "a cable would exceed the winch's acceleration limit";
    case Status::kBusOverload:
      return "the cyclic CAN traffic exceeds the bus-load budget";
    case Status::kCapacityExceeded:
      return "a fixed-capacity buffer is full";
    case Status::kOutOfRange:
      return "a value is outside the representable range";
    case Status::kTimeJump:
      return "time ran backwards or jumped further than one cycle may cover";
    case Status::kStartMismatch:
      return "the cables are not at the lengths the move starts from";
    case Status::kRefused:
      return "the move was refused before motion";
    case Status::kFault:
      return "a fault is latched: the drives are stopped until a reset";
    case Status::kWinchMismatch:
      return "the drive master's winch parameters differ from the robot's (the setpoints are quantised with the "
             "robot's)";
    case Status::kDiverged:
      return "the predicted motion of the free coordinates diverged: the move is refused";
    case Status::kUnstableZeroDynamics:
      return "with the controlled point's motion prescribed, the free coordinates' dynamics are unstable";
    case Status::kUnavailable:
      return "not available yet (a network or a bus interface not up): a retry may succeed";
    case Status::kIoError:
      return "a file could not be read or written";
    case Status::kFollowingError:
      return "a cable's following error would not fit its following-error window";
  }
  return "unknown status";
}

}  // namespace cdpr
