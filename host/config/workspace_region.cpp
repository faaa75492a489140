#include "cdpr/host/config/workspace_region.hpp"

#include <algorithm>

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

}  // namespace cdpr::host
