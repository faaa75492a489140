#include "cdpr/host/estimation/damped_sinusoid_fit.hpp"

#include <cmath>

namespace cdpr::host {

DampedSinusoidCost::DampedSinusoidCost(const double* t, const double* y, int samples, double weight, int modes)
    : t_(t), y_(y), n_(samples), k_(modes), w_(weight) {
  set_num_residuals(samples);
  mutable_parameter_block_sizes()->push_back(2 * modes);
  mutable_parameter_block_sizes()->push_back(2 * modes + 1);
}

double DampedSinusoidCost::model(const double* theta, const double* beta, int modes, double t) {
  double v = beta[0];
  for (int k = 0; k < modes; ++k) {
    const double e = std::exp(-theta[2 * k] * t);
    v += e * (beta[1 + 2 * k] * std::cos(theta[2 * k + 1] * t) + beta[2 + 2 * k] * std::sin(theta[2 * k + 1] * t));
  }
  return v;
}

bool DampedSinusoidCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double* theta = parameters[0];
  const double* beta = parameters[1];
  double* jt = jacobians ? jacobians[0] : nullptr;
  double* jb = jacobians ? jacobians[1] : nullptr;
  const int nt = 2 * k_, nb = 2 * k_ + 1;
  for (int i = 0; i < n_; ++i) {
    const double t = t_[i];
    double v = beta[0];
    if (jb) jb[i * nb] = -w_;
    for (int k = 0; k < k_; ++k) {
      const double e = std::exp(-theta[2 * k] * t);
      const double c = std::cos(theta[2 * k + 1] * t), s = std::sin(theta[2 * k + 1] * t);
      const double A = beta[1 + 2 * k], B = beta[2 + 2 * k];
      const double osc = e * (A * c + B * s);
      v += osc;
      if (jt) {
        jt[i * nt + 2 * k] = w_ * t * osc;                        // −∂/∂a of −model
        jt[i * nt + 2 * k + 1] = -w_ * t * e * (-A * s + B * c);  // −∂/∂ω
      }
      if (jb) {
        jb[i * nb + 1 + 2 * k] = -w_ * e * c;
        jb[i * nb + 2 + 2 * k] = -w_ * e * s;
      }
    }
    residuals[i] = w_ * (y_[i] - v);
  }
  return true;
}

}  // namespace cdpr::host
