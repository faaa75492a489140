// cdpr-sim's own part over the runner (host/app): the plant's options, the simulated clock, per move
// the residual oscillation after arrival measured on the plant beside the generator's prediction, the
// minimum tensions and the slack events; the summary as text and JSON.
#pragma once

#include <string>
#include <vector>

#include "cdpr/host/app/program_options.hpp"

namespace cdpr::host {

struct SimOptions {
  std::string json_path;
  double hold = 2.0, min_tension = 1.0;
  double ea = 0.0, cable_damping = 0.0;  // given (ea_given, damping_given): override the robot file
  bool ea_given = false, damping_given = false;
  std::vector<double> platform_damping;  // linear, angular (empty: the robot file's)
  bool realtime = false, force = false;
  // --plant-robot: the robot the plant and the drives are (the controller, planner and predictions
  // use --robot); empty: the same robot.
  std::string plant_robot_file;
};

// The exit status: 0 done (slack cables are reported, not failures); 1 a fault or a refusal at run
// time; 2 refused before any motion, or bad options.
int run_simulation(const ProgramOptions& options, const SimOptions& sim);

}  // namespace cdpr::host
