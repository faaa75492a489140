// `--calibrate` in both programs (cdpr-sim, winch-controller), one implementation: the options, the
// poses chosen and their goals given to prepare_run (the same planning and checks as every goal), the
// recorder in the loop, and after the loop the analysis, the identification and the files beside
// --out:
//   OUT                      the identified robot (comments of --robot kept where its text allows)
//   OUT.rows.json            the measured rows: lengths through --robot's encoder zeros (cdpr ident reads them)
//   OUT.experiments.json     the same rows through OUT's encoder zeros (for cdpr freq --lengths on OUT)
//   OUT.poseNN.csv           each pose's torque record from the excitation on (cdpr estimate reads it)
//   OUT.poseNN.lengths.csv   the drives' lengths over the same cycles
//   OUT.report.json, stderr  per pose the frequencies measured and modelled before and after; the
//                            parameters with σ; the design's information beside random poses
// (OUT without its .yaml suffix for the companions). Every file is written to a temporary name and renamed.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cdpr/host/app/calibration_options.hpp"
#include "cdpr/host/app/run_setup.hpp"
#include "cdpr/host/calibration/calibration_analysis.hpp"
#include "cdpr/host/calibration/calibration_plan.hpp"
#include "cdpr/host/calibration/calibration_recorder.hpp"

namespace cdpr::host {

class CalibrationRun {
 public:
  // kInvalidArgument for bad options (--out missing, unknown tiers, ranges).
  Error configure(const CalibrationOptions& options, const std::string& robot_file);
  const CalibrationSettings& settings() const { return settings_; }
  // For RunRequest::goals: the poses chosen, two goals each (the shaped approach, the excitation).
  Error goals(const RunSetup& s, const RunRequest& request, std::vector<GoalSpec>& goals);
  const CalibrationPlan& plan() const { return plan_; }
  // Before the loop: the recorder (allocates the records).
  CalibrationRecorder& start(const RunSetup& s, const control::WinchController& controller, LineSink* lines);
  // After the loop: analyse, identify, write the files, print the report; `report` is what
  // OUT.report.json holds (for a program's own summary). An Error when nothing could be identified or a
  // file could not be written.
  Error finish(const RunSetup& s, nlohmann::json& report);

 private:
  nlohmann::json report_json(const CalibrationResult& res, std::size_t recorded) const;

  CalibrationOptions options_;
  std::string robot_file_;
  CalibrationSettings settings_;
  CalibrationPlan plan_;
  std::unique_ptr<CalibrationRecorder> recorder_;
};

}  // namespace cdpr::host
