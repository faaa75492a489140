// Cable length ↔ drive position counts for one winch, with velocity and acceleration limits:
//   counts = sign · (l − length_offset) / (2π r_drum) · gear_ratio · counts_per_rev
#pragma once

#include <cstdint>

#include "cdpr/status.hpp"
#include "cdpr/winch/winch_params.hpp"

namespace cdpr::bus {

struct WinchLimits {
  double max_speed = 0.5;  // m/s of cable
  double max_accel = 5.0;  // m/s² of cable
  // The one check of a setpoint step against these limits: from `previous_length` moving at
  // `previous_rate`, the next setpoint `length` dt later has rate (l − l_prev)/dt and acceleration
  // (rate − previous_rate)/dt (finite differences of the stream the drive receives). kSpeedLimit or
  // kAccelerationLimit (speed first) beyond the limits, with a relative tolerance of 1e-9.
  Status check_step(double previous_rate, double previous_length, double length, double dt, double& rate,
                    double& accel) const;
};

// What the master compares (docs/control-and-bus.md "The following-error window"): in cycle k its newest
// target l_k with the position the drive reported at SYNC k-1, where the drive had just reached l_{k-2}
// (it interpolates each target over the period after its SYNC) or, sampling a little before the SYNC,
// a bit less: the error is l_k - l_{k-2} plus at most one more period, so at most |l_k - l_{k-3}|.
inline constexpr int kFollowingLagPeriods = 3;
// The derived window: this many times the lag at the winch's top speed (room for the drive's own
// position loop and for accelerations), and never under the window of slow winches.
inline constexpr double kFollowingWindowMargin = 2.0;
inline constexpr double kMinFollowingWindow = 0.02;  // m

// The following-error window (m) of a winch at a control period (s): its `following_error` when set
// (> 0), else max(kMinFollowingWindow, kFollowingWindowMargin · max_speed · kFollowingLagPeriods · period).
double following_window(const WinchParams& params, const WinchLimits& limits, double period);

struct WinchMap {
  WinchParams params;
  WinchLimits limits;
  double counts_per_metre() const;
  // kOutOfRange when the counts would leave the int32 range, kNotFinite for NaN/Inf.
  Status to_counts(double length, std::int32_t& counts) const;
  double to_length(std::int32_t counts) const;
};

}  // namespace cdpr::bus
