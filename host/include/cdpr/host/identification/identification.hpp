// Parameter identification from measured cable lengths and natural frequencies (Ceres): residuals
// (f_model − f_exp)/σ_f for every identified mode at the equilibrium of each row's lengths, pose and
// tension residuals where the rows measure them, and priors (the robot file's values with a stated σ)
// that hold weakly observable parameters in place. Derivatives: row_model.hpp (the templated model in
// Jets, the implicit-function theorem, the eigenvalue sensitivity).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cdpr/host/error.hpp"
#include "cdpr/host/identification/experiment_rows.hpp"
#include "cdpr/host/identification/parameters.hpp"

namespace cdpr::host {

struct IdentSettings {
  std::vector<Tier> tiers{Tier::kCom, Tier::kInertia, Tier::kGravity, Tier::kOffsets};
  double sigma_f = 0.03;       // Hz, of a measured frequency
  double sigma_rel = 0.0;      // > 0: the σ of a measured frequency is this × f_exp instead (relative errors)
  double sigma_pose = 1e-3;    // m and rad, of a measured pose coordinate
  double sigma_tension = 2.0;  // N, of a measured tension
  // Priors' σ: how far from the robot file a parameter may go before it costs as much as one σ_f.
  double prior_com = 0.02, prior_inertia = 0.3 /* × the factor's largest entry */, prior_gravity = 0.02,
         prior_mass = 0.1 /* × m */, prior_offset = 0.02, prior_attachment = 0.01, prior_pulley = 0.02,
         prior_radius = 0.005;
  double prior_scale = 1.0;        // all priors' σ × this (large: nearly free)
  double degenerate_guard = 0.02;  // measured modes whose model neighbour, unmeasured, is this close are dropped
  // A robust loss on the frequency residuals (ceres::HuberLoss at this many σ_f; 0: plain least
  // squares): a few rows far off (a mispicked FFT peak) then pull less.
  double huber = 0.0;
  int max_iterations = 50;
  std::function<void(int iteration, double cost)> progress;  // each Ceres iteration
};

struct ParameterEstimate {
  std::string name;
  double initial = 0.0, value = 0.0, sigma = 0.0;
};

struct IdentResult {
  std::string termination;  // Ceres' termination type
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  int residuals = 0;          // data residuals (priors apart)
  int dropped = 0;            // measured frequencies left out by the degenerate-pair guard
  double chi2_reduced = 0.0;  // 2 × data cost / (data residuals − parameters): σ × its root when above 1
  ParameterLayout layout;
  std::vector<double> flat;  // the estimate
  std::vector<ParameterEstimate> parameters;
  Eigen::MatrixXd correlation;
  Eigen::VectorXd singular_values;        // of the data Jacobian with columns scaled by the priors' σ
  std::string weakest_direction;          // the smallest one's largest components
  std::vector<std::string> unobservable;  // directions with a relative singular value < 1e-6: held by priors
  Robot robot;                            // the identified robot (offsets in the winches' length_offset)
  std::vector<double> offsets;            // δ per robot-file cable (m)
};

// Fills `result` as far as the fit got: kInvalidArgument (settings, rows), a row's equilibrium
// status, kInvalidRobot (the identified robot fails validation) or kNoConvergence (Ceres stopped
// early: `result` is complete, the caller may still use it).
Error identify(const Robot& robot, const std::vector<ExperimentRow>& rows, const IdentSettings& settings,
               IdentResult& result);

// Every flat parameter's prior σ (the settings' priors for the robot, × prior_scale), in the layout's
// order: what the fit holds each parameter with, and what an experiment design weighs against.
std::vector<double> prior_sigmas(const Robot& robot, const ParameterLayout& layout, const IdentSettings& settings);

// A row's model frequencies paired with its measured ones (NaN where the model has no such mode or
// the equilibrium fails), with `robot` and per-cable length `offsets` (empty: none).
std::vector<double> predict_row(const Robot& robot, const std::vector<double>& offsets, const ExperimentRow& row);

}  // namespace cdpr::host
