// The coordinates the user controls (`--controlled`): one reading of the option for every `cdpr`
// subcommand and both programs (cdpr-sim, winch-controller), and one warning for the values a pose
// gives its free coordinates (they are not held: only where the equilibrium search starts).
#pragma once

#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr::host {

// "x y z e1 e2 e3" names or indices 0..5 → the controlled split; empty: the robot's default
// (x y z e3 for 4 cables, ...). kInvalidArgument naming --controlled when they are not n distinct
// coordinates.
Result<CoordinateSplit> controlled_split(const Robot& robot, const std::vector<std::string>& names);

// For each non-zero value `pose` gives a free coordinate of `split`: a warning naming `option`
// ("--pose", "--from", "--to", ...). A pose of another size gives none.
std::vector<std::string> free_value_warnings(const CoordinateSplit& split, const std::string& option,
                                             const std::vector<double>& pose);

}  // namespace cdpr::host
