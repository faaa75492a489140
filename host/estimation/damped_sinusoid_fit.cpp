#include "cdpr/host/estimation/damped_sinusoid_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include <ceres/ceres.h>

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
    // A growing mode overflows: no number, a step Ceres must not take (never a residual of 1e300).
    if (!std::isfinite(residuals[i])) return false;
  }
  return true;
}

double damped_sinusoid_rms(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, int c, const std::vector<double>& theta,
                           const std::vector<double>& beta_c, int modes) {
  const int n = static_cast<int>(t.size());
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = y(i, c) - DampedSinusoidCost::model(theta.data(), beta_c.data(), modes, t[i]);
    s += r * r;
  }
  return std::sqrt(s / n);
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// One weighted least-squares solve of θ and every β (Schur: the channels' β eliminated first).
void solve_pass(ceres::Problem& problem, std::vector<std::vector<double>>& beta, std::vector<double>& theta,
                int max_iterations, ceres::Solver::Summary& summary) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (std::vector<double>& b : beta) ordering->AddElementToGroup(b.data(), 0);
  ordering->AddElementToGroup(theta.data(), 1);
  options.linear_solver_ordering = ordering;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-15;
  options.parameter_tolerance = 1e-14;
  options.gradient_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  ceres::Solve(options, &problem, &summary);
}

// The uncertainties of the modes from the covariance of θ, scaled by the reduced χ².
void mode_uncertainties(ceres::Problem& problem, std::vector<double>& theta, double chi2, DampedSinusoidFit& out) {
  const int K = static_cast<int>(theta.size()) / 2;
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = -1;
  copt.min_reciprocal_condition_number = 1e-14;
  std::vector<double> cov(4 * K * K, 0.0);
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> blocks{{theta.data(), theta.data()}};
  const bool have =
      covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(theta.data(), theta.data(), cov.data());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.frequency_sigma_hz.assign(K, nan);
  out.damping_sigma.assign(K, nan);
  if (!have) return;  // unknown, not zero
  for (int m = 0; m < K; ++m) {
    const double a = theta[2 * m], w = std::fabs(theta[2 * m + 1]);
    const double caa = cov[(2 * m) * 2 * K + 2 * m] * chi2, cww = cov[(2 * m + 1) * 2 * K + 2 * m + 1] * chi2,
                 caw = cov[(2 * m) * 2 * K + 2 * m + 1] * chi2;
    const double r3 = std::pow(a * a + w * w, 1.5);
    const double dz_da = w * w / r3, dz_dw = -a * w / r3;
    out.frequency_sigma_hz[m] = std::sqrt(cww) / (2.0 * kPi);
    out.damping_sigma[m] =
        std::sqrt(std::max(0.0, dz_da * dz_da * caa + 2 * dz_da * dz_dw * caw + dz_dw * dz_dw * cww));
  }
}

}  // namespace

Error fit_damped_sinusoids(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const Eigen::VectorXd& scale,
                           int max_iterations, std::vector<double>& theta, std::vector<std::vector<double>>& beta,
                           Eigen::VectorXd& sigma, DampedSinusoidFit& out) {
  const int n = static_cast<int>(t.size()), channels = static_cast<int>(y.cols());
  const int K = static_cast<int>(theta.size()) / 2;
  // Two passes: weighted by each channel's spread, then by its residual noise (maximum likelihood).
  for (int pass = 0; pass < 2; ++pass) {
    ceres::Problem::Options popt;
    ceres::Problem problem(popt);
    std::vector<Eigen::VectorXd> ys(channels);
    for (int c = 0; c < channels; ++c) {
      ys[c] = y.col(c);
      problem.AddResidualBlock(new DampedSinusoidCost(t.data(), ys[c].data(), n, 1.0 / sigma[c], K), nullptr,
                               theta.data(), beta[c].data());
    }
    ceres::Solver::Summary summary;
    solve_pass(problem, beta, theta, max_iterations, summary);
    out.iterations += static_cast<int>(summary.iterations.size());
    out.termination = ceres::TerminationTypeToString(summary.termination_type);
    if (summary.termination_type == ceres::FAILURE || summary.termination_type == ceres::USER_FAILURE)
      return make_error(Status::kNoConvergence, "the damped-sinusoid fit failed: " + summary.message);
    for (int c = 0; c < channels; ++c)
      sigma[c] = std::max(damped_sinusoid_rms(t, y, c, theta, beta[c], K), 1e-15 * scale[c]);
    if (pass == 1) {
      const double dof = static_cast<double>(n) * channels - (2.0 * K + channels * (2.0 * K + 1));
      mode_uncertainties(problem, theta, 2.0 * summary.final_cost / std::max(1.0, dof), out);
    }
  }
  return Error::ok();
}

}  // namespace cdpr::host
