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
};

// Stable machine-readable name, e.g. "kSlackCable" (used in the CLI's JSON "status").
const char* status_name(Status status);
// One-line human explanation.
const char* status_message(Status status);

}  // namespace cdpr
