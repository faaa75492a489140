// Every fallible call returns a Status that names the cause. Never a silent NaN.
#pragma once

namespace cdpr {

enum class Status {
  kOk = 0,
  kInvalidRobot,            // the robot description failed validation
  kInvalidArgument,         // a size or an index is out of range
  kNotFinite,               // NaN or Inf in an input
  kAttachmentInsidePulley,  // A lies inside the pulley circle: no tangent exists (eq. 1-2)
  kSingular,                // a Jacobian lost rank (direct-kinematics or representation singularity)
  kNoConvergence,           // a bounded iteration ran out of iterations
  kSlackCable,              // a cable tension is not strictly positive at equilibrium
  kUnstable,                // the equilibrium is not stable (eq. 54)
  kEigenFailure,            // the eigen solver did not converge
  kWrongState,              // the command cannot be taken in the current state (e.g. a move while moving)
  kSpeedLimit,              // a cable-length step exceeds the winch's speed limit
  kAccelerationLimit,       // a cable-length step exceeds the winch's acceleration limit
  kBusOverload,             // the cyclic CAN traffic exceeds the bus-load budget
  kCapacityExceeded,        // a fixed-capacity buffer, queue or table is full
  kOutOfRange,              // a value outside what the target can represent (e.g. drive counts beyond int32)
  kTimeJump,                // time ran backwards or jumped further than one call may cover
  kStartMismatch,           // the drives are not at the lengths a move starts from
  kRefused,                 // a move that its check refused before motion was submitted
  kFault,                   // a latched fault: the drives are quick-stopped until a reset
  kWinchMismatch,           // the drive master's winch parameters are not the robot's (generator and bus disagree)
  kDiverged,                // the predicted free motion ran away (the internal dynamics' integration diverged)
  kUnstableZeroDynamics,    // prescribing the controlled point's motion makes the free coordinates' dynamics unstable
  kUnavailable,             // a resource not there yet (a network, a CAN interface down): a retry may succeed
  kIoError,                 // a file could not be read or written whole (host: a full disk, EIO, an existing output)
  kFollowingError,          // a cable's predicted following error does not fit its following-error window
};

// Stable machine-readable name, e.g. "kSlackCable" (used in the CLI's JSON "status").
const char* status_name(Status status);
// One-line human explanation.
const char* status_message(Status status);

}  // namespace cdpr
