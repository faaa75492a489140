// The nonlinear least-squares model that refines the pencil's estimates (Ceres), one residual block
// per channel c:
//   y_c(t) = b_c + Σ_k e^{−a_k t} (A_ck cos ω_k t + B_ck sin ω_k t)
// with the modes' decay rates and frequencies θ = [a_1, ω_1, …, a_K, ω_K] shared by every channel
// and the channel's offset and amplitudes β_c = [b_c, A_c1, B_c1, …] its own. The residuals are
// w_c (y_c(t_i) − model); with w_c = 1/σ_c (the channel's noise) the fit is the maximum-likelihood
// estimate for white Gaussian noise, whose covariance approaches the Cramér–Rao bound.
#pragma once

#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "cdpr/host/error.hpp"

namespace cdpr::host {

class DampedSinusoidCost : public ceres::CostFunction {
 public:
  // `t` and `y` of one channel (t from the record's start), `weight` w_c, `modes` K.
  DampedSinusoidCost(const double* t, const double* y, int samples, double weight, int modes);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  // The model alone at time t (for residuals and tests).
  static double model(const double* theta, const double* beta, int modes, double t);

 private:
  const double* t_;
  const double* y_;
  int n_, k_;
  double w_;
};

// The root mean square of channel c's residual y_c(t_i) − model over the record.
double damped_sinusoid_rms(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, int c, const std::vector<double>& theta,
                           const std::vector<double>& beta_c, int modes);

// What the fit reports beside the refined parameters.
struct DampedSinusoidFit {
  int iterations = 0;                      // Ceres' iterations over both passes
  std::string termination;                 // Ceres' last termination type
  std::vector<double> frequency_sigma_hz;  // per mode, 1σ of ω/2π; NaN when the covariance is unknown
  std::vector<double> damping_sigma;       // per mode, 1σ of ζ; NaN when the covariance is unknown
};

// The maximum-likelihood fit of every channel of `y` (samples × channels, t from the record's start)
// from the starting θ (2K) and β (per channel, 2K + 1), both refined in place. Two passes: weighted by
// `sigma` (in: each channel's spread), then by each channel's residual noise (out: that noise, at
// least 1e-15 × `scale`). The covariance of θ (DENSE_SVD, the residuals whitened, scaled by the
// reduced χ²) gives the uncertainties: a fit that cannot tell two poles apart gives none rather than a
// wrong one. kNoConvergence when Ceres fails (`out` still says how far it went).
Error fit_damped_sinusoids(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const Eigen::VectorXd& scale,
                           int max_iterations, std::vector<double>& theta, std::vector<std::vector<double>>& beta,
                           Eigen::VectorXd& sigma, DampedSinusoidFit& out);

}  // namespace cdpr::host
