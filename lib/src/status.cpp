#include "cdpr/status.hpp"

namespace cdpr {

const char* status_name(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kInvalidRobot: return "kInvalidRobot";
    case Status::kInvalidArgument: return "kInvalidArgument";
    case Status::kNotFinite: return "kNotFinite";
    case Status::kAttachmentInsidePulley: return "kAttachmentInsidePulley";
    case Status::kSingular: return "kSingular";
    case Status::kNoConvergence: return "kNoConvergence";
    case Status::kSlackCable: return "kSlackCable";
    case Status::kUnstable: return "kUnstable";
    case Status::kEigenFailure: return "kEigenFailure";
  }
  return "kUnknown";
}

const char* status_message(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kInvalidRobot: return "the robot description is invalid";
    case Status::kInvalidArgument: return "an argument is out of range";
    case Status::kNotFinite: return "an input is NaN or infinite";
    case Status::kAttachmentInsidePulley: return "a cable attachment lies inside its pulley: the pose is unreachable";
    case Status::kSingular: return "the kinematic Jacobian is singular at this pose";
    case Status::kNoConvergence: return "the iteration did not converge within its bound";
    case Status::kSlackCable: return "a cable would be slack (tension <= 0): no equilibrium with all cables taut";
    case Status::kUnstable: return "the equilibrium is unstable";
    case Status::kEigenFailure: return "the eigenvalue solver did not converge";
  }
  return "unknown status";
}

}  // namespace cdpr
