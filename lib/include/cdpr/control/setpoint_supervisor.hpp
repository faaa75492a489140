// The winch limits on the setpoint stream, per cable: speed and acceleration of every step, as
// finite differences of consecutive setpoints (what a CSP drive receives). One object for both uses:
// check_move() runs it over the dry run before motion, the controller over every cycle.
#pragma once

#include "cdpr/bus/winch_map.hpp"
#include "cdpr/capacity.hpp"
#include "cdpr/status.hpp"

namespace cdpr::control {

struct SetpointLimits {
  int n = 0;             // cables
  double period = 1e-3;  // s between setpoints (the control period)
  bus::WinchLimits cable[kMaxCables];
};

// The first limit a stream exceeded.
struct LimitViolation {
  Status status = Status::kOk;  // kSpeedLimit, kAccelerationLimit or kNotFinite
  int cable = -1;
  double value = 0.0;  // the speed (m/s) or acceleration (m/s²) the step needs
  double limit = 0.0;  // the winch's limit
  double at = 0.0;     // s into the move
};

// Peaks over everything checked since the last reset (|rate|, |acceleration|, and when), and the
// following error the master will see: |l_k - l_{k-kFollowingLagPeriods}| (bus/winch_map.hpp).
struct StepPeaks {
  double rate[kMaxCables] = {}, rate_at[kMaxCables] = {};
  double accel[kMaxCables] = {}, accel_at[kMaxCables] = {};
  double following[kMaxCables] = {}, following_at[kMaxCables] = {};
};

class SetpointSupervisor {
 public:
  // kInvalidArgument for n outside 2..5, a period ≤ 0 or limits that are not positive.
  Status init(const SetpointLimits& limits);
  // At rest at `lengths` (n values): the next check measures from here, and the peaks restart.
  void reset(const double* lengths);
  // The next setpoint, `at` s into the move: kOk advances the state; otherwise `violation` names the
  // first cable and limit, and the state stays (the step was not taken).
  Status check(const double* lengths, double at, LimitViolation& violation);
  // Takes the step whatever the limits say (a dry run measuring the peaks past a violation).
  void accept(const double* lengths, double at);

  const SetpointLimits& limits() const { return limits_; }
  const StepPeaks& peaks() const { return peaks_; }

 private:
  void commit(const double* lengths, const double* rate, const double* accel, double at);
  SetpointLimits limits_;
  double length_[kMaxCables] = {}, rate_[kMaxCables] = {};
  double history_[bus::kFollowingLagPeriods][kMaxCables] = {};  // the last lengths, a ring (oldest at next_)
  int next_ = 0;
  StepPeaks peaks_;
};

}  // namespace cdpr::control
