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
// A file over kMaxRobotFileBytes is refused before it is read.
inline constexpr unsigned long kMaxRobotFileBytes = 1ul << 20;  // 1 MiB
Result<RobotFile> load_robot_file(const std::string& path);
// `origin` names the text in errors (a path, or "<string>").
Result<RobotFile> parse_robot_yaml(const std::string& text, const std::string& origin);
// The YAML that parse_robot_yaml() reads back into the same robot (full double precision).
// With `sim`, its `sim` section too (what a file that had one must keep, e.g. after identification).
std::string robot_to_yaml(const Robot& robot, const PlantSettings* sim = nullptr);

}  // namespace cdpr::host

namespace cdpr::host {

// The robot file `original_text` (which loaded as `original`) with the values that differ in `updated`
// rewritten in place, every comment and the layout kept: the changed scalars are found by the
// positions yaml-cpp gives each node (no YAML written by hand). An Error says why the file cannot be
// edited so (a changed value the file does not spell out, a quoted number): the caller then writes
// robot_to_yaml() and says that comments are not kept. The result is checked: it loads as `updated`.
Result<std::string> update_robot_yaml(const std::string& original_text, const RobotFile& original,
                                      const Robot& updated);

}  // namespace cdpr::host
