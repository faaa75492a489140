#include "cdpr/control/setpoint_supervisor.hpp"

#include <cmath>

namespace cdpr::control {

Status SetpointSupervisor::init(const SetpointLimits& limits) {
  if (limits.n < kMinCables || limits.n > kMaxCables || !(limits.period > 0.0)) return Status::kInvalidArgument;
  for (int i = 0; i < limits.n; ++i)
    if (!(limits.cable[i].max_speed > 0.0) || !(limits.cable[i].max_accel > 0.0)) return Status::kInvalidArgument;
  limits_ = limits;
  for (int i = 0; i < kMaxCables; ++i) length_[i] = rate_[i] = 0.0;
  peaks_ = StepPeaks{};
  return Status::kOk;
}

void SetpointSupervisor::reset(const double* lengths) {
  for (int i = 0; i < limits_.n; ++i) {
    length_[i] = lengths[i];
    rate_[i] = 0.0;
    for (int k = 0; k < bus::kFollowingLagPeriods; ++k) history_[k][i] = lengths[i];
  }
  next_ = 0;
  peaks_ = StepPeaks{};
}

Status SetpointSupervisor::check(const double* lengths, double at, LimitViolation& violation) {
  double rate[kMaxCables], accel[kMaxCables];
  for (int i = 0; i < limits_.n; ++i) {
    const bus::WinchLimits& w = limits_.cable[i];
    const Status st = w.check_step(rate_[i], length_[i], lengths[i], limits_.period, rate[i], accel[i]);
    if (st != Status::kOk) {
      violation.status = st;
      violation.cable = i;
      violation.value = st == Status::kSpeedLimit ? rate[i] : accel[i];
      violation.limit = st == Status::kSpeedLimit ? w.max_speed : w.max_accel;
      violation.at = at;
      return st;
    }
  }
  commit(lengths, rate, accel, at);
  return Status::kOk;
}

void SetpointSupervisor::accept(const double* lengths, double at) {
  double rate[kMaxCables], accel[kMaxCables];
  for (int i = 0; i < limits_.n; ++i)  // the verdict is ignored: rate and acceleration are what it measured
    limits_.cable[i].check_step(rate_[i], length_[i], lengths[i], limits_.period, rate[i], accel[i]);
  commit(lengths, rate, accel, at);
}

void SetpointSupervisor::commit(const double* lengths, const double* rate, const double* accel, double at) {
  for (int i = 0; i < limits_.n; ++i) {
    length_[i] = lengths[i];
    rate_[i] = rate[i];
    if (std::fabs(rate[i]) > peaks_.rate[i]) {
      peaks_.rate[i] = std::fabs(rate[i]);
      peaks_.rate_at[i] = at;
    }
    if (std::fabs(accel[i]) > peaks_.accel[i]) {
      peaks_.accel[i] = std::fabs(accel[i]);
      peaks_.accel_at[i] = at;
    }
    const double following = std::fabs(lengths[i] - history_[next_][i]);
    if (following > peaks_.following[i]) {
      peaks_.following[i] = following;
      peaks_.following_at[i] = at;
    }
    history_[next_][i] = lengths[i];
  }
  next_ = (next_ + 1) % bus::kFollowingLagPeriods;
}

}  // namespace cdpr::control
