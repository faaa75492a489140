// A starting pose for the equilibrium from cable lengths when the user has none: the level platform
// whose cable lengths best match l, found by a bounded scan down the vertical through the pulleys'
// centroid, then Gauss-Newton on the position (least squares: n = 2 has a free direction, and the
// minimum-norm step keeps it where the scan put it).
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

Status hanging_pose_guess(const Robot& robot, const VecN<double>& lengths, Vec6<double>& guess);

}  // namespace cdpr
