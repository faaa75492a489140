// From the calibration's records to the identified robot: per pose the free oscillation in the
// drives' torque channels (the torque is the cable tension through the drum and the gear, plus
// friction that does not ring while the drums stand still: a linear image of the platform's motion,
// so its poles are the platform's), block-averaged to a rate ten times the highest model frequency
// and given to the matrix pencil (pencil_estimator.hpp); the lengths the drives measured (through the
// controller's winch map: its encoder zeros, whose error the offsets tier identifies); each estimated
// mode paired with the model's at those lengths by its shape in the tensions and its frequency; the rows in `cdpr
// ident`'s experiments format (a mode not found is left out and named); then the identification (identification.hpp)
// and, per pose, the frequencies measured and modelled before and after.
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
  // Per model mode (ascending): the measured frequency paired with it (NaN: not found, and left out of
  // the fit) and its 1σ, the model's at the measured lengths before (the robot calibrated) and after
  // (the identified one). f_measured is what the fit takes: the pencil's frequency × elastic_ratio
  // (f_rigid / f_elastic of the robot calibrated at these lengths; 1 with rigid cables), f_raw the
  // pencil's own; mac the pair's shape agreement in the tensions (NaN: not found).
  std::vector<double> f_measured, f_sigma, f_before, f_after, f_raw, elastic_ratio, mac;
  std::string missing;           // the model modes not found at this pose, each with why ("" when all were)
  std::vector<int> pencil_mode;  // per model mode the pencil's mode paired with it (−1: none)
  std::vector<double> f_model;   // the model's frequencies the last pairing used (the robot identified's)
  bool measured = false;         // the record gave lengths and a pencil estimate
  VecN<double> unstretched;      // m, the drives' lengths (pr.lengths is them stretched)
  Vec6<double> guess = Vec6<double>::Zero();  // the model's equilibrium at the measured lengths
  double min_torque_permille = 0.0;           // the lowest torque sample of any drive (a slack cable reads ~0)
  std::string problem;                        // why the pose gave no row ("" when it did)
};

struct CalibrationResult {
  std::vector<PoseResult> poses;
  std::vector<ExperimentRow> rows;  // the poses that gave a frequency
  IdentResult ident;
  int pairing_rounds = 0;  // fits, each with the pairing renewed by the robot the last identified
  Error ident_error;       // the identification's status (kNoConvergence: the result is still complete)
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
