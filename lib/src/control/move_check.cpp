#include "cdpr/control/move_check.hpp"

#include <cmath>

namespace cdpr::control {
namespace {

// Feeds every streamed setpoint to the supervisor, exactly as the cycle will.
class LimitObserver final : public SetpointObserver {
 public:
  explicit LimitObserver(StepSupervisor& supervisor) : supervisor_(supervisor) {}
  Status observe(const Setpoint& s) override {
    if (first_) {
      supervisor_.reset(s.lengths.data());
      first_ = false;
      return Status::kOk;
    }
    return supervisor_.check(s.lengths.data(), s.t, violation);
  }
  LimitViolation violation;

 private:
  StepSupervisor& supervisor_;
  bool first_ = true;
};

}  // namespace

Status check_move(const Robot& robot, const StepLimits& limits, const Plan& plan, CheckedMove& out) {
  out.plan_ = plan;
  out.report_ = MoveReport{};
  MoveReport& r = out.report_;
  StepSupervisor supervisor;
  if (limits.n != robot.n || std::fabs(plan.control_period - limits.period) > 1e-12 * limits.period ||
      supervisor.init(limits) != Status::kOk) {
    r.status = Status::kInvalidArgument;
    return r.status;
  }
  LimitObserver observer(supervisor);
  SetpointGenerator generator;
  r.status = generator.start(robot, plan, &r.tensions, &observer);
  r.violation = observer.violation;
  r.peaks = supervisor.peaks();
  return r.status;
}

}  // namespace cdpr::control
