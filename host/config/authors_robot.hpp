// The authors' calibrated-robot JSON (../shared/data/unibo-experiments/robot-calibrated.json, the
// conversion of IRMA-LAB/cdpr_matlab's Grab_prototype_44.json: d, r, a_local, x y z per cable,
// com_local, inertia_G_local, gravity_dir, g) read as a robot file: the node below is handed to the
// robot file's own parser, so every check of a robot file applies. Private to host/config.
#pragma once

#include <yaml-cpp/yaml.h>

namespace cdpr::host {

// Whether `root` is in the authors' format (it has their platform keys).
bool is_authors_robot(const YAML::Node& root);
// The robot file's node for it: cables named by their id, the pulley frames and radii, the
// attachments, the CoM and inertia, gravity g·gravity_dir, the angle convention of `rotation`; no
// winch entries (the simulated drives' defaults, node id = the cable's position). A key of theirs it
// does not know (or given twice) or a value it cannot take throws yaml_keys::KeyError, as the robot
// file's own keys do.
YAML::Node authors_robot_node(const YAML::Node& authors);

}  // namespace cdpr::host
