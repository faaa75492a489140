#include "cdpr/bus/winch_map.hpp"

#include <cmath>

namespace cdpr {
namespace bus {

double following_window(const WinchParams& params, const WinchLimits& limits, double period) {
  if (params.following_error > 0.0) return params.following_error;
  return std::fmax(kMinFollowingWindow, kFollowingWindowMargin * limits.max_speed * kFollowingLagPeriods * period);
}

double WinchMap::counts_per_metre() const {
  return params.counts_per_metre();
}

Status WinchMap::to_counts(double length, std::int32_t& counts) const {
  if (!std::isfinite(length)) return Status::kNotFinite;
  const double c = params.counts(length);
  if (!(c >= -2147483648.0 && c <= 2147483647.0)) return Status::kOutOfRange;
  counts = static_cast<std::int32_t>(c);
  return Status::kOk;
}

double WinchMap::to_length(std::int32_t counts) const {
  return params.length_offset + counts / counts_per_metre();
}

Status WinchLimits::check_step(double previous_rate, double previous_length, double length, double dt, double& rate,
                               double& accel) const {
  if (!std::isfinite(length) || !std::isfinite(previous_length) || !std::isfinite(previous_rate))
    return Status::kNotFinite;
  if (!(dt > 0.0)) return Status::kInvalidArgument;
  constexpr double kTolerance = 1.0 + 1e-9;
  rate = (length - previous_length) / dt;
  accel = (rate - previous_rate) / dt;
  if (std::fabs(rate) > max_speed * kTolerance) return Status::kSpeedLimit;
  if (std::fabs(accel) > max_accel * kTolerance) return Status::kAccelerationLimit;
  return Status::kOk;
}

}  // namespace bus
}  // namespace cdpr
