#include "cdpr/host/config/controlled_coordinates.hpp"

#include <cstdio>

namespace cdpr::host {

Result<CoordinateSplit> controlled_split(const Robot& robot, const std::vector<std::string>& names) {
  CoordinateSplit split;
  if (names.empty()) {
    if (default_controlled_split(robot.n, split) != Status::kOk)
      return make_error(Status::kInvalidArgument,
                        "no default controlled coordinates for " + std::to_string(robot.n) + " cables");
    return split;
  }
  if (static_cast<int>(names.size()) != robot.n)
    return make_error(Status::kInvalidArgument, "--controlled needs exactly n = " + std::to_string(robot.n) +
                                                    " coordinates for this robot, got " + std::to_string(names.size()));
  int idx[kMaxCables];
  for (int k = 0; k < robot.n; ++k) {
    idx[k] = coordinate_index(names[k].c_str());
    if (idx[k] < 0)
      return make_error(Status::kInvalidArgument,
                        "--controlled: unknown coordinate '" + names[k] + "' (use x y z e1 e2 e3 or 0..5)");
  }
  if (make_split(robot.n, idx, split) != Status::kOk)
    return make_error(Status::kInvalidArgument, "--controlled names a coordinate twice");
  return split;
}

std::vector<std::string> free_value_warnings(const CoordinateSplit& split, const std::string& option,
                                             const std::vector<double>& pose) {
  std::vector<std::string> out;
  std::string held;
  for (int k = 0; k < split.n; ++k) held += std::string(k ? " " : "") + coordinate_name(split.dependent_at(k));
  for (int j = 0; j < split.free_count() && pose.size() == 6; ++j) {
    const int c = split.free_at(j);
    if (pose[c] == 0.0) continue;
    char value[32];
    std::snprintf(value, sizeof value, "%g", pose[c]);
    out.push_back(option + ": " + coordinate_name(c) + " " + value + " is a free coordinate of this robot (" + held +
                  " are held): it is not held, only where the equilibrium search starts; the platform settles where "
                  "the cables and gravity put it");
  }
  return out;
}

}  // namespace cdpr::host
