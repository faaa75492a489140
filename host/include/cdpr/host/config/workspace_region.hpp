// Where a robot's platform can be, before anything is computed: the region `cdpr workspace` maps by
// default and the calibration searches for poses, from the pulleys alone.
#pragma once

#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr::host {

// The pulleys' horizontal bounding box (shrunk 5 % on each side) and three heights below the lowest
// pulley at 0.5, 0.9 and 1.3 times half the box's larger side (two cables: the x-z plane's vertical
// range). Ranges already given (non-empty) are kept.
void default_workspace_ranges(const Robot& robot, std::vector<double>& x, std::vector<double>& y,
                              std::vector<double>& z);

// Whether a goal's position is within the robot's reach: inside the box of the pulleys' exit points,
// widened by half its size and down to twice its height below the lowest (a platform hangs below
// its pulleys), and its angles within +-pi/2: kOutOfRange naming the bound it breaks.
Error within_reach(const Robot& robot, const Vec6<double>& goal);

}  // namespace cdpr::host
