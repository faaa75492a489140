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

struct WinchMap {
  WinchParams params;
  WinchLimits limits;
  double counts_per_metre() const;
  // kOutOfRange when the counts would leave the int32 range, kNotFinite for NaN/Inf.
  Status to_counts(double length, std::int32_t& counts) const;
  double to_length(std::int32_t counts) const;
};

}  // namespace cdpr::bus
