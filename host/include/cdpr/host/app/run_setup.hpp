// Everything a program does before anything moves, one implementation for winch-controller and
// cdpr-sim: the robot file (refused with file, key and reason; warnings printed), the controller
// configuration (control::make_controller_config: the same period at any --rate in both programs),
// the start pose (a stable equilibrium of --from), and every goal planned and checked (tensions and
// winch limits over the whole dry run), each from where the last one leaves the winches, with its
// record for the PLAN channel. A refusal here is a bad configuration: the programs exit 2.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/control/winch_controller.hpp"
#include "cdpr/host/app/program_options.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/host/control/move_defaults.hpp"
#include "cdpr/host/control/plan_record.hpp"

namespace cdpr::host {

struct RunSetup;

// A goal a program adds to --to's (the calibration's poses and excitations), planned and checked as
// every goal is, from where the last one leaves the winches.
struct GoalSpec {
  Vec6<double> goal = Vec6<double>::Zero();
  // The unshaped trapezoid (STD_T) of duration T instead of the program's law: an excitation.
  bool unshaped = false;
  // The program's law with the band shaper, whatever the program's shaper: robust over the whole band
  // to frequencies some % off, for a move whose model is not yet trusted (a calibration's approach).
  bool robust = false;
  double T = 0.0, alpha = 0.5;
  double hold = -1.0;  // s after arrival before the next goal (< 0: the program's hold)
  int tag = -1;        // the caller's (the calibration's pose)
};

// What a program adds to the shared options.
struct RunRequest {
  double hold_time = 1.0;    // s after each arrival (the planner's dry run, a command's plan)
  double min_tension = 1.0;  // N: a move whose predicted tension falls below is refused
  bool force = false;        // run a move refused for its tensions anyway (cdpr-sim --force)
  bool real_drives = false;  // every cable needs its winch entry (winch-controller --can)
  bool log_plans = false;    // a line per planned move ("[ t s] move 1 planned: ...")
  // The plant's settings from the robot file's sim section, adjusted by the program's options (and
  // checked); the tensions are judged on these cables unless --rigid-cables.
  std::function<Error(PlantSettings&)> plant;
  // After the controller configuration is made, before it is checked: the program's own part (packing,
  // the bus-load check).
  std::function<Error(const Robot&, control::ControllerConfig&)> configure;
  // After the start pose, before the goals are planned: goals after --to's (the calibration's).
  std::function<Error(const RunSetup&, std::vector<GoalSpec>&)> goals;
};

struct PreparedMove {
  control::CheckedMove move;
  PlanRecord record;
  std::string law;        // as given (--law)
  bool forced = false;    // refused by its check, run anyway (--force)
  std::string refusal;    // why the real check refused it
  double hold = -1.0;     // s after arrival before the next goal (< 0: the program's)
  int tag = -1;           // GoalSpec::tag
  bool unshaped = false;  // GoalSpec::unshaped (an excitation)
};

struct RunSetup {
  RobotFile file;       // the robot (its address is stable: the controller keeps it), the sim section
  PlantSettings plant;  // the sim section after the program's options
  control::ControllerConfig config;
  control::SetpointLimits limits;  // what every move (and a command's) is checked against
  CoordinateSplit controlled;
  bool from_given = false;
  Vec6<double> start_pose = Vec6<double>::Zero();  // the equilibrium at --from (zero without it)
  VecN<double> start_lengths;                      // its cable lengths (zero counts without --from)
  MoveDefaults defaults;                           // how every goal is planned, from the options or over LCM
  std::vector<std::unique_ptr<PreparedMove>> moves;

  const Robot& robot() const { return file.robot; }
  double period() const { return config.master.sync_period_us * 1e-6; }
  std::vector<const control::CheckedMove*> checked_moves() const;
  std::vector<PlanRecord> plan_records() const;
};

// One goal planned and checked from `at` as prepare_run plans each (`law` names the program's law;
// an unshaped goal is STD_T): an Error when refused, the reason in the words of the options.
Error plan_goal_spec(const RunSetup& s, const RunRequest& request, const std::string& law, std::size_t k,
                     const Vec6<double>& at, const GoalSpec& g, PreparedMove& m);

Result<std::unique_ptr<RunSetup>> prepare_run(const ProgramOptions& options, const RunRequest& request);

// "[    1.234 s] what", flushed: the programs' own lines.
void log_line(double t, const std::string& what);

}  // namespace cdpr::host
