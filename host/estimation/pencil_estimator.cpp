#include "cdpr/host/estimation/pencil_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <memory>

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <Eigen/Dense>

#include "cdpr/host/estimation/damped_sinusoid_fit.hpp"

namespace cdpr::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Pole {
  double a, omega;  // e^{−a t} cos/sin(ω t)
  double energy = 0.0;
};

// The linear part: offsets and amplitudes of every channel for given poles (one QR for all channels).
Eigen::MatrixXd linear_amplitudes(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const std::vector<Pole>& poles) {
  const int n = static_cast<int>(t.size()), k = static_cast<int>(poles.size());
  Eigen::MatrixXd phi(n, 2 * k + 1);
  for (int i = 0; i < n; ++i) {
    phi(i, 0) = 1.0;
    for (int m = 0; m < k; ++m) {
      const double e = std::exp(-poles[m].a * t[i]);
      phi(i, 1 + 2 * m) = e * std::cos(poles[m].omega * t[i]);
      phi(i, 2 + 2 * m) = e * std::sin(poles[m].omega * t[i]);
    }
  }
  return phi.colPivHouseholderQr().solve(y);  // (2k+1) × channels
}

}  // namespace

FrequencyEstimate estimate_pencil(const OscillationRecord& record, const PencilOptions& o) {
  FrequencyEstimate e;
  e.method = "pencil";
  e.error = check_record(record);
  if (!e.error.empty()) {
    e.status = Status::kInvalidArgument;
    return e;
  }
  if (o.max_modes < 1 || o.max_modes > 20 || o.max_pencil < 8 || !(o.order_threshold > 1.0)) {
    e.status = Status::kInvalidArgument;
    e.error = "pencil options: 1 <= max_modes <= 20, max_pencil >= 8, order_threshold > 1";
    return e;
  }
  const int n = record.samples(), channels = record.channels();
  const double dt = record.step();
  const double duration = n * dt;
  Eigen::VectorXd t(n);
  for (int i = 0; i < n; ++i) t[i] = record.t[i] - record.t[0];
  const double f_low = o.min_frequency_hz > 0.0 ? o.min_frequency_hz : 1.0 / duration;
  const double f_high = o.max_frequency_hz > 0.0 ? o.max_frequency_hz : 0.45 / dt;

  // Each channel without its mean and scaled to unit spread, so that no unit dominates the subspace.
  Eigen::MatrixXd y = record.y;
  Eigen::VectorXd scale(channels);
  for (int c = 0; c < channels; ++c) {
    y.col(c).array() -= y.col(c).mean();
    scale[c] = std::sqrt(y.col(c).squaredNorm() / n);
    y.col(c) /= scale[c];
  }
  const int L = std::clamp(n / 3, 2 * o.max_modes + 2, o.max_pencil);
  const int rows = n - L;
  // Right singular vectors of the stacked Hankel matrices [H_1; …; H_C], H_c(i, j) = y_c(i + j):
  // the eigenvectors of Σ H_cᵀ H_c ((L+1)² instead of an SVD of C(n−L) rows).
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(L + 1, L + 1);
  Eigen::MatrixXd H(rows, L + 1);
  for (int c = 0; c < channels; ++c) {
    for (int j = 0; j <= L; ++j) H.col(j) = y.col(c).segment(j, rows);
    gram.selfadjointView<Eigen::Lower>().rankUpdate(H.transpose());
  }
  gram = gram.selfadjointView<Eigen::Lower>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  if (eig.info() != Eigen::Success) {
    e.status = Status::kEigenFailure;
    e.error = "the Hankel matrix's singular value decomposition did not converge";
    return e;
  }
  Eigen::VectorXd sv(L + 1);  // descending singular values
  for (int i = 0; i <= L; ++i) sv[i] = std::sqrt(std::max(0.0, eig.eigenvalues()[L - i]));
  const int cap = std::min(2 * o.max_modes + 2, L / 2);
  std::vector<double> tail(sv.data() + cap, sv.data() + L + 1);
  std::nth_element(tail.begin(), tail.begin() + tail.size() / 2, tail.end());
  const double floor = tail[tail.size() / 2];
  int order = 0;
  while (order < cap && sv[order] > std::max(1e-10 * sv[0], o.order_threshold * floor)) ++order;
  if (order < 2) {
    e.status = Status::kNoConvergence;
    e.error = fmt::format(
        "no oscillation above the noise: the largest singular values are {:.3g}, {:.3g} against a "
        "noise floor of {:.3g}",
        sv[0], sv[1], floor);
    return e;
  }
  Eigen::MatrixXd V(L + 1, order);
  for (int i = 0; i < order; ++i) V.col(i) = eig.eigenvectors().col(L - i);
  const Eigen::MatrixXd X = V.topRows(L).completeOrthogonalDecomposition().solve(V.bottomRows(L));
  const Eigen::EigenSolver<Eigen::MatrixXd> pencil(X, false);
  if (pencil.info() != Eigen::Success) {
    e.status = Status::kEigenFailure;
    e.error = "the pencil's eigenvalues did not converge";
    return e;
  }
  std::vector<Pole> poles;
  for (int i = 0; i < order; ++i) {
    const std::complex<double> z = pencil.eigenvalues()[i];
    if (!(z.imag() > 0.0) || std::abs(z) < 1e-12) continue;
    const std::complex<double> s = std::log(z) / dt;
    const double f = s.imag() / (2.0 * kPi);
    if (f <= f_low || f >= f_high || -s.real() < -2.0 / duration) continue;  // no growing "modes"
    poles.push_back({-s.real(), s.imag()});
  }
  if (poles.empty()) {
    e.status = Status::kNoConvergence;
    e.error = fmt::format("no oscillatory pole between {:.3g} and {:.3g} Hz", f_low, f_high);
    return e;
  }
  // The strongest max_modes poles by their energy over the record, in every channel's own scale.
  {
    const Eigen::MatrixXd coef = linear_amplitudes(t, y, poles);
    for (std::size_t m = 0; m < poles.size(); ++m) {
      const double a = poles[m].a;
      const double decay = a * duration > 1e-9 ? (1.0 - std::exp(-2.0 * a * duration)) / (2.0 * a * duration) : 1.0;
      poles[m].energy = (coef.row(1 + 2 * m).squaredNorm() + coef.row(2 + 2 * m).squaredNorm()) * decay;
    }
    std::sort(poles.begin(), poles.end(), [](const Pole& a, const Pole& b) { return a.energy > b.energy; });
    if (static_cast<int>(poles.size()) > o.max_modes) poles.resize(o.max_modes);
  }
  const int K = static_cast<int>(poles.size());
  Eigen::MatrixXd coef = linear_amplitudes(t, record.y, poles);  // raw units from here
  std::vector<double> theta(2 * K);
  for (int m = 0; m < K; ++m) {
    theta[2 * m] = poles[m].a;
    theta[2 * m + 1] = poles[m].omega;
  }
  std::vector<std::vector<double>> beta(channels, std::vector<double>(2 * K + 1));
  for (int c = 0; c < channels; ++c)
    for (int j = 0; j <= 2 * K; ++j) beta[c][j] = coef(j, c);
  Eigen::VectorXd sigma = scale;  // per channel: its spread, then its residual noise
  auto residual_rms = [&](int c) {
    double s = 0.0;
    for (int i = 0; i < n; ++i) {
      const double r = record.y(i, c) - DampedSinusoidCost::model(theta.data(), beta[c].data(), K, t[i]);
      s += r * r;
    }
    return std::sqrt(s / n);
  };
  e.termination = "pencil only";
  if (o.refine) {
    // Two passes: weighted by each channel's spread, then by its residual noise (maximum likelihood).
    for (int pass = 0; pass < 2; ++pass) {
      ceres::Problem::Options popt;
      ceres::Problem problem(popt);
      std::vector<Eigen::VectorXd> ys(channels);
      for (int c = 0; c < channels; ++c) {
        ys[c] = record.y.col(c);
        problem.AddResidualBlock(new DampedSinusoidCost(t.data(), ys[c].data(), n, 1.0 / sigma[c], K), nullptr,
                                 theta.data(), beta[c].data());
      }
      ceres::Solver::Options options;
      options.linear_solver_type = ceres::DENSE_SCHUR;
      auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
      for (int c = 0; c < channels; ++c) ordering->AddElementToGroup(beta[c].data(), 0);
      ordering->AddElementToGroup(theta.data(), 1);
      options.linear_solver_ordering = ordering;
      options.max_num_iterations = o.max_iterations;
      options.function_tolerance = 1e-15;
      options.parameter_tolerance = 1e-14;
      options.gradient_tolerance = 1e-16;
      options.logging_type = ceres::SILENT;
      options.num_threads = 1;
      ceres::Solver::Summary summary;
      ceres::Solve(options, &problem, &summary);
      e.iterations += static_cast<int>(summary.iterations.size());
      e.termination = ceres::TerminationTypeToString(summary.termination_type);
      if (summary.termination_type == ceres::FAILURE || summary.termination_type == ceres::USER_FAILURE) {
        e.status = Status::kNoConvergence;
        e.error = "the damped-sinusoid fit failed: " + summary.message;
        return e;
      }
      for (int c = 0; c < channels; ++c) sigma[c] = std::max(residual_rms(c), 1e-15 * scale[c]);
      if (pass == 1) {
        // Uncertainties: the covariance of θ with the residuals whitened by σ_c, scaled by the reduced χ².
        const double dof = static_cast<double>(n) * channels - (2.0 * K + channels * (2.0 * K + 1));
        const double chi2 = 2.0 * summary.final_cost / std::max(1.0, dof);
        ceres::Covariance::Options copt;
        copt.algorithm_type = ceres::DENSE_SVD;
        copt.null_space_rank = -1;
        copt.min_reciprocal_condition_number = 1e-14;
        std::vector<double> cov(4 * K * K, 0.0);
        // DENSE_SVD: a fit that cannot tell two poles apart gives no σ rather than a wrong one.
        ceres::Covariance covariance(copt);
        std::vector<std::pair<const double*, const double*>> blocks{{theta.data(), theta.data()}};
        const bool have = covariance.Compute(blocks, &problem) &&
                          covariance.GetCovarianceBlock(theta.data(), theta.data(), cov.data());
        for (int m = 0; m < K; ++m) {
          const double a = theta[2 * m], w = std::fabs(theta[2 * m + 1]);
          const double caa = cov[(2 * m) * 2 * K + 2 * m] * chi2, cww = cov[(2 * m + 1) * 2 * K + 2 * m + 1] * chi2,
                       caw = cov[(2 * m) * 2 * K + 2 * m + 1] * chi2;
          const double r3 = std::pow(a * a + w * w, 1.5);
          const double dz_da = w * w / r3, dz_dw = -a * w / r3;
          poles[m].energy = 0.0;
          poles[m].a = a;
          poles[m].omega = w;
          e.modes.push_back(EstimatedMode{});
          EstimatedMode& mode = e.modes.back();
          if (!have) {  // unknown, not zero
            mode.uncertainty_hz = std::numeric_limits<double>::quiet_NaN();
            continue;
          }
          mode.uncertainty_hz = std::sqrt(cww) / (2.0 * kPi);
          mode.damping_sigma =
              std::sqrt(std::max(0.0, dz_da * dz_da * caa + 2 * dz_da * dz_dw * caw + dz_dw * dz_dw * cww));
        }
      }
    }
  }
  double total = 0.0;
  for (int c = 0; c < channels; ++c) {
    const double r = residual_rms(c);
    total += r * r;
  }
  e.noise_rms = std::sqrt(total / channels);
  if (!o.refine) e.modes.assign(K, EstimatedMode{});
  for (int m = 0; m < K; ++m) {
    EstimatedMode& mode = e.modes[m];
    const double a = theta[2 * m], w = std::fabs(theta[2 * m + 1]);
    mode.frequency_hz = w / (2.0 * kPi);  // the damped frequency: what the record oscillates at
    mode.damping = a / std::sqrt(a * a + w * w);
    mode.complex_shape.resize(channels);
    for (int c = 0; c < channels; ++c) {
      // A cos + B sin = Re((A − iB) e^{iωt}); a negative ω (the fit may cross zero) flips B.
      const double sign = theta[2 * m + 1] < 0 ? -1.0 : 1.0;
      mode.complex_shape[c] = {beta[c][1 + 2 * m], -sign * beta[c][2 + 2 * m]};
      mode.amplitude = std::max(mode.amplitude, std::abs(mode.complex_shape[c]));
    }
    mode.shape = real_shape(mode.complex_shape);
  }
  std::sort(e.modes.begin(), e.modes.end(),
            [](const EstimatedMode& a, const EstimatedMode& b) { return a.frequency_hz < b.frequency_hz; });
  return e;
}

}  // namespace cdpr::host
