// The MODAL message at a setpoint (Sections III-IV): the static equilibrium with the setpoint's
// controlled coordinates, its natural frequencies, stability and tensions. A pure function of the
// robot and the setpoint; the telemetry publisher calls it at the modal rate, never the cycle.
#pragma once

#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/modal_t.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/setpoint_t.hpp"

namespace cdpr::host {

// `controlled`: the program's controlled coordinates (n = 0, or another n: the robot's default).
cdpr::modal_t modal_message(const Robot& robot, const CoordinateSplit& controlled, const cdpr::setpoint_t& s);

}  // namespace cdpr::host
