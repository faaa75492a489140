#include "cdpr/bus/winch_map.hpp"

#include <cmath>

namespace cdpr::bus {

double WinchMap::counts_per_metre() const {
  return params.sign * params.gear_ratio * params.counts_per_rev / (2.0 * kPi * params.drum_radius);
}

Status WinchMap::to_counts(double length, std::int32_t& counts) const {
  if (!std::isfinite(length)) return Status::kNotFinite;
  const double c = std::round((length - params.length_offset) * counts_per_metre());
  if (!(c >= -2147483648.0 && c <= 2147483647.0)) return Status::kInvalidArgument;
  counts = static_cast<std::int32_t>(c);
  return Status::kOk;
}

double WinchMap::to_length(std::int32_t counts) const { return params.length_offset + counts / counts_per_metre(); }

Status WinchMap::check_step(double previous_rate, double previous_length, double length, double dt, double& rate) const {
  if (!std::isfinite(length) || !std::isfinite(previous_length) || !(dt > 0.0)) return Status::kNotFinite;
  rate = (length - previous_length) / dt;
  if (std::fabs(rate) > limits.max_speed * (1.0 + 1e-9)) return Status::kInvalidArgument;
  if (std::fabs(rate - previous_rate) / dt > limits.max_accel * (1.0 + 1e-9)) return Status::kInvalidArgument;
  return Status::kOk;
}

}  // namespace cdpr::bus
