// Cable length ↔ drive position counts for one winch, with velocity and acceleration limits:
//   counts = sign · (l − length_offset) / (2π r_drum) · gear_ratio · counts_per_rev
#pragma once

#include <cstdint>

#include "cdpr/model/robot.hpp"
#include "cdpr/status.hpp"

namespace cdpr::bus {

struct WinchLimits {
  double max_speed = 0.5;  // m/s of cable
  double max_accel = 5.0;  // m/s² of cable
};

struct WinchMap {
  WinchParams params;
  WinchLimits limits;
  double counts_per_metre() const;
  // kInvalidArgument when the counts would leave the int32 range.
  Status to_counts(double length, std::int32_t& counts) const;
  double to_length(std::int32_t counts) const;
  // Whether the step between consecutive setpoints (dt apart) keeps speed and acceleration limits.
  Status check_step(double previous_rate, double previous_length, double length, double dt, double& rate) const;
};

}  // namespace cdpr::bus
