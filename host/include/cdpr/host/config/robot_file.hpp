// Robot files (YAML, design.md §4) <-> cdpr::Robot. Strict: unknown keys, missing keys, wrong
// shapes and everything validate_robot() refuses come back as an error naming the file, the key
// and the reason.
#pragma once

#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/host/sim/plant_settings.hpp"

namespace cdpr::host {

// What a robot file holds besides the robot.
struct RobotFile {
  Robot robot;
  // The optional `sim` section: the simulated plant's cables and damping (defaults when absent).
  bool has_sim = false;
  PlantSettings sim;
  // Loaded, but a person should hear: a name shortened to the firmware's record, implausible scales
  // (a file in millimetres, a mass in grams). "key: what".
  std::vector<std::string> warnings;
  // Whether every cable has its `winch` entry. Without one a cable gets WinchParams' defaults with
  // node id = its index + 1: enough for the model and simulated drives, not for real ones.
  bool winch_given = true;
  // Per cable, the vendor EDS its winch names (`winch: {eds: FILE}`, relative to the robot file), or "".
  std::vector<std::string> winch_eds;
};

// A refusal is kInvalidRobot with the message "file: key: reason" (no key when the file as a whole
// is at fault: "file: cannot be opened", "file: not valid YAML: ...").
Result<RobotFile> load_robot_file(const std::string& path);
// `origin` names the text in errors (a path, or "<string>").
Result<RobotFile> parse_robot_yaml(const std::string& text, const std::string& origin);
// The YAML that parse_robot_yaml() reads back into the same robot (full double precision).
// With `sim`, its `sim` section too (what a file that had one must keep, e.g. after identification).
std::string robot_to_yaml(const Robot& robot, const PlantSettings* sim = nullptr);

}  // namespace cdpr::host
