#include "cdpr/control/move_check.hpp"

#include <cmath>

namespace cdpr::control {
namespace {

// Feeds every streamed setpoint to the supervisor, exactly as the cycle will. The dry run goes on
// after a first violation (recorded), so the report also has the tensions of the whole move.
class LimitObserver final : public SetpointObserver {
 public:
  explicit LimitObserver(SetpointSupervisor& supervisor) : supervisor_(supervisor) {}
  Status observe(const Setpoint& s) override {
    if (first_) {
      supervisor_.reset(s.lengths.data());
      first_ = false;
      return Status::kOk;
    }
    LimitViolation v;
    if (supervisor_.check(s.lengths.data(), s.t, v) != Status::kOk) {
      if (violation.status == Status::kOk) violation = v;
      supervisor_.accept(s.lengths.data(), s.t);  // measure the rest of the stream from here
    }
    return Status::kOk;
  }
  LimitViolation violation;

 private:
  SetpointSupervisor& supervisor_;
  bool first_ = true;
};

// Each cable's predicted following error (the dry run's peaks) against its window.
FollowingPrediction predict_following(const Robot& robot, const SetpointLimits& limits, const StepPeaks& peaks) {
  FollowingPrediction f;
  double worst = -1.0;
  for (int i = 0; i < robot.n; ++i) {
    f.window[i] = bus::following_window(robot.cables[i].winch, limits.cable[i], limits.period);
    const double share = peaks.following[i] / f.window[i];
    if (share > worst) {
      worst = share;
      f.worst_cable = i;
    }
    if (!(peaks.following[i] <= f.window[i])) f.fits = false;
  }
  return f;
}

}  // namespace

Status check_move(const Robot& robot, const SetpointLimits& limits, const Plan& plan, CheckedMove& out) {
  out.plan_ = plan;
  out.limits_ = limits;
  out.report_ = MoveReport{};
  MoveReport& r = out.report_;
  SetpointSupervisor supervisor;
  if (limits.n != robot.n || std::fabs(plan.control_period - limits.period) > 1e-12 * limits.period ||
      supervisor.init(limits) != Status::kOk) {
    r.status = Status::kInvalidArgument;
    return r.status;
  }
  LimitObserver observer(supervisor);
  SetpointGenerator generator;
  const Status dry_run = generator.check_and_arm(robot, plan, &r.tensions, &observer);
  r.violation = observer.violation;
  r.peaks = supervisor.peaks();
  r.following = predict_following(robot, limits, r.peaks);
  // A winch that cannot follow comes first, then a drive that would trail out of its window; then the
  // tensions; then any other failure of the run.
  if (r.violation.status != Status::kOk)
    r.status = r.violation.status;
  else if (!r.following.fits)
    r.status = Status::kFollowingError;
  else
    r.status = dry_run;
  return r.status;
}

bool same_limits(const SetpointLimits& a, const SetpointLimits& b) {
  if (a.n != b.n || a.period != b.period) return false;
  for (int i = 0; i < a.n; ++i)
    if (a.cable[i].max_speed != b.cable[i].max_speed || a.cable[i].max_accel != b.cable[i].max_accel) return false;
  return true;
}

}  // namespace cdpr::control
