#include "cdpr/host/config/workspace_region.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cdpr/kinematics/coordinate_split.hpp"

namespace cdpr::host {

void default_workspace_ranges(const Robot& robot, std::vector<double>& x, std::vector<double>& y,
                              std::vector<double>& z) {
  Vec3<double> lo = robot.cables[0].d, hi = robot.cables[0].d;
  for (int i = 1; i < robot.n; ++i) {
    lo = lo.cwiseMin(robot.cables[i].d);
    hi = hi.cwiseMax(robot.cables[i].d);
  }
  const Vec3<double> shrink = 0.05 * (hi - lo);
  if (x.empty()) x = {lo.x() + shrink.x(), hi.x() - shrink.x()};
  if (y.empty()) y = {lo.y() + shrink.y(), hi.y() - shrink.y()};
  const double half = 0.5 * std::max(hi.x() - lo.x(), hi.y() - lo.y());
  if (z.empty()) {
    if (robot.n == 2)
      z = {lo.z() - 1.3 * half, lo.z() - 0.1 * half};  // the x-z plane's vertical range
    else
      z = {lo.z() - 0.5 * half, lo.z() - 0.9 * half, lo.z() - 1.3 * half};
  }
}

Error within_reach(const Robot& robot, const Vec6<double>& goal) {
  Vec3<double> lo = robot.cables[0].d, hi = robot.cables[0].d;
  for (int i = 1; i < robot.n; ++i) {
    lo = lo.cwiseMin(robot.cables[i].d);
    hi = hi.cwiseMax(robot.cables[i].d);
  }
  const Vec3<double> span = hi - lo;
  const double size = span.maxCoeff();
  const double low[3] = {lo.x() - 0.5 * span.x(), lo.y() - 0.5 * span.y(), lo.z() - 2.0 * size};
  const double high[3] = {hi.x() + 0.5 * span.x(), hi.y() + 0.5 * span.y(), hi.z() + 0.5 * span.z()};
  char b[200];
  for (int k = 0; k < 3; ++k)
    if (!(goal[k] >= low[k] && goal[k] <= high[k])) {
      std::snprintf(b, sizeof b, "goal %s = %g m is outside the robot's reach [%.3f, %.3f] m (its pulleys' box)",
                    coordinate_name(k), goal[k], low[k], high[k]);
      return make_error(Status::kOutOfRange, b);
    }
  for (int k = 3; k < 6; ++k)
    if (!(std::fabs(goal[k]) <= 0.5 * kPi)) {
      std::snprintf(b, sizeof b, "goal %s = %g rad is outside the robot's reach [-pi/2, pi/2]", coordinate_name(k),
                    goal[k]);
      return make_error(Status::kOutOfRange, b);
    }
  return Error::ok();
}

}  // namespace cdpr::host
