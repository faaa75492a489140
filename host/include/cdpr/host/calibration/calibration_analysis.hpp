// From the calibration's records to the identified robot: per pose the free oscillation in the
// drives' torque channels (the torque is the cable tension through the drum and the gear, plus
// friction that does not ring while the drums stand still: a linear image of the platform's motion,
// so its poles are the platform's), block-averaged to a rate ten times the highest model frequency
// and given to the matrix pencil (pencil_estimator.hpp); the lengths the drives measured (through the
// controller's winch map: its encoder zeros, whose error the offsets tier identifies); each estimated
// frequency paired with the nearest of the model's at those lengths; the rows in `cdpr ident`'s
// experiments format; then the identification (identification.hpp) and, per pose, the frequencies
// measured and modelled before and after.
#pragma once

#include <string>
#include <vector>

#include "cdpr/host/calibration/calibration_plan.hpp"
#include "cdpr/host/calibration/calibration_recorder.hpp"
#include "cdpr/host/estimation/frequency_estimate.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"
#include "cdpr/host/identification/identification.hpp"

namespace cdpr::host {

struct PoseResult {
  int pose = -1;                 // from 0
  VecN<double> lengths;          // m, the mean of the drives' measured lengths over the record
  VecN<double> torque_permille;  // the mean torque per drive over the record
  FrequencyEstimate estimate;    // the pencil on the torque channels
  // Per model mode (ascending): the measured frequency paired with it (0: none) and its 1σ, the
  // model's at the measured lengths before (the robot calibrated) and after (the identified one).
  // f_measured is what the fit takes: the pencil's frequency × elastic_ratio (f_rigid / f_elastic
  // of the robot calibrated at these lengths; 1 with rigid cables), f_raw the pencil's own.
  std::vector<double> f_measured, f_sigma, f_before, f_after, f_raw, elastic_ratio;
  double min_torque_permille = 0.0;  // the lowest torque sample of any drive (a slack cable reads ~0)
  std::string problem;               // why the pose gave no row ("" when it did)
};

struct CalibrationResult {
  std::vector<PoseResult> poses;
  std::vector<ExperimentRow> rows;  // the poses that gave a frequency
  IdentResult ident;
  Error ident_error;  // the identification's status (kNoConvergence: the result is still complete)
};

// The record of one pose as `cdpr estimate` reads it (t from 0, one torque channel per drive).
OscillationRecord torque_record(const Robot& robot, const PoseRecord& record);

// kInvalidArgument when no pose gave a row; the identification's error in `ident_error` otherwise.
Error analyse_calibration(const Robot& robot, const CalibrationPlan& plan, const std::vector<PoseRecord>& records,
                          const CalibrationSettings& settings, CalibrationResult& out);

// The rows as an experiments file (`cdpr ident --experiments`): cables by name, l, f_exp (0: not
// found) with the model's f_model beside them (which mode each is), the pose as a guess.
std::string rows_json(const Robot& robot, const std::vector<ExperimentRow>& rows,
                      const std::vector<std::vector<double>>& f_model, const std::string& lengths_map);

}  // namespace cdpr::host
