// A move judged before any motion, outside the cycle (it takes tens of milliseconds): the plan's
// dry run (SetpointGenerator::check_and_arm: tensions over the move and a hold window) with the controller's
// own winch-limit check (SetpointSupervisor) over every setpoint the cycle would stream. The controller
// takes only a CheckedMove, and only an accepted one.
#pragma once

#include "cdpr/control/setpoint_supervisor.hpp"
#include "cdpr/motion/setpoint_generator.hpp"

namespace cdpr::control {

// The following error the master will see over the move, per cable, against its window: the dry run's
// largest |l_k - l_{k-kFollowingLagPeriods}| (bus/winch_map.hpp: the newest target against the position
// the drive reported), beside bus::following_window (the robot file's, else derived from the limits).
struct FollowingPrediction {
  double window[kMaxCables] = {};  // m
  int worst_cable = -1;            // the cable with the largest share of its window
  bool fits = true;                // every cable's peak (peaks.following) within its window
};

struct MoveReport {
  // kOk, or why the move is refused: kSpeedLimit or kAccelerationLimit (violation), kFollowingError
  // (following), kSlackCable (tensions.worst_cable, worst_time), or the plan's or the generator's own
  // status. Every check runs over the whole move whichever refuses it, so each reason is in the report.
  Status status = Status::kOk;
  TensionPrediction tensions;
  LimitViolation violation;
  FollowingPrediction following;
  StepPeaks peaks;  // per cable, over the whole move as checked
};

class CheckedMove {
 public:
  bool accepted() const { return report_.status == Status::kOk; }
  const Plan& plan() const { return plan_; }
  const MoveReport& report() const { return report_; }
  const SetpointLimits& limits() const { return limits_; }  // what it was checked against

 private:
  friend Status check_move(const Robot& robot, const SetpointLimits& limits, const Plan& plan, CheckedMove& out);
  Plan plan_;
  MoveReport report_;
  SetpointLimits limits_;
};

// Whether two sets of limits are the same (a move checked against one is valid under the other).
bool same_limits(const SetpointLimits& a, const SetpointLimits& b);

// Judges `plan` for `robot` under `limits` (the controller's: WinchController::limits()); returns and
// records the verdict. The plan's control period must be the limits' period (kInvalidArgument).
Status check_move(const Robot& robot, const SetpointLimits& limits, const Plan& plan, CheckedMove& out);

}  // namespace cdpr::control
