// Where a robot's platform can be, before anything is computed: the region `cdpr workspace` maps by
// default and the calibration searches for poses, from the pulleys alone.
#pragma once

#include <vector>

#include "cdpr/model/robot.hpp"

namespace cdpr::host {

// The pulleys' horizontal bounding box (shrunk 5 % on each side) and three heights below the lowest
// pulley at 0.5, 0.9 and 1.3 times half the box's larger side (two cables: the x-z plane's vertical
// range). Ranges already given (non-empty) are kept.
void default_workspace_ranges(const Robot& robot, std::vector<double>& x, std::vector<double>& y,
                              std::vector<double>& z);

}  // namespace cdpr::host
