// The nonlinear least-squares model that refines the pencil's estimates (Ceres), one residual block
// per channel c:
//   y_c(t) = b_c + Σ_k e^{−a_k t} (A_ck cos ω_k t + B_ck sin ω_k t)
// with the modes' decay rates and frequencies θ = [a_1, ω_1, …, a_K, ω_K] shared by every channel
// and the channel's offset and amplitudes β_c = [b_c, A_c1, B_c1, …] its own. The residuals are
// w_c (y_c(t_i) − model); with w_c = 1/σ_c (the channel's noise) the fit is the maximum-likelihood
// estimate for white Gaussian noise, whose covariance approaches the Cramér–Rao bound.
#pragma once

#include <vector>

#include <ceres/cost_function.h>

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

}  // namespace cdpr::host
