#include "cdpr/host/estimation/pencil_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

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

// Each channel without its mean and scaled to unit spread, so that no unit dominates the subspace.
Eigen::MatrixXd normalised(const OscillationRecord& record, Eigen::VectorXd& scale) {
  const int n = record.samples(), channels = record.channels();
  Eigen::MatrixXd y = record.y;
  scale.resize(channels);
  for (int c = 0; c < channels; ++c) {
    y.col(c).array() -= y.col(c).mean();
    scale[c] = std::sqrt(y.col(c).squaredNorm() / n);
    y.col(c) /= scale[c];
  }
  return y;
}

// The signal subspace: the right singular vectors of the stacked Hankel matrices [H_1; …; H_C],
// H_c(i, j) = y_c(i + j), as the eigenvectors of Σ H_cᵀ H_c ((L+1)² instead of an SVD of C(n−L)
// rows), the model order from the singular values above the noise floor.
Error signal_subspace(const Eigen::MatrixXd& y, const PencilOptions& o, Eigen::MatrixXd& V) {
  const int n = static_cast<int>(y.rows()), channels = static_cast<int>(y.cols());
  const int L = std::clamp(n / 3, 2 * o.max_modes + 2, o.max_pencil);
  const int rows = n - L;
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(L + 1, L + 1);
  Eigen::MatrixXd H(rows, L + 1);
  for (int c = 0; c < channels; ++c) {
    for (int j = 0; j <= L; ++j) H.col(j) = y.col(c).segment(j, rows);
    gram.selfadjointView<Eigen::Lower>().rankUpdate(H.transpose());
  }
  gram = gram.selfadjointView<Eigen::Lower>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  if (eig.info() != Eigen::Success)
    return make_error(Status::kEigenFailure, "the Hankel matrix's singular value decomposition did not converge");
  Eigen::VectorXd sv(L + 1);  // descending singular values
  for (int i = 0; i <= L; ++i) sv[i] = std::sqrt(std::max(0.0, eig.eigenvalues()[L - i]));
  const int cap = std::min(2 * o.max_modes + 2, L / 2);
  std::vector<double> tail(sv.data() + cap, sv.data() + L + 1);
  std::nth_element(tail.begin(), tail.begin() + tail.size() / 2, tail.end());
  const double floor = tail[tail.size() / 2];
  int order = 0;
  while (order < cap && sv[order] > std::max(1e-10 * sv[0], o.order_threshold * floor)) ++order;
  if (order < 2)
    return make_error(Status::kNoConvergence,
                      fmt::format("no oscillation above the noise: the largest singular values are {:.3g}, {:.3g} "
                                  "against a noise floor of {:.3g}",
                                  sv[0], sv[1], floor));
  V.resize(L + 1, order);
  for (int i = 0; i < order; ++i) V.col(i) = eig.eigenvectors().col(L - i);
  return Error::ok();
}

// The poles z = e^{(−a+iω)Δt} from the subspace's shift invariance, oscillatory, between f_low and
// f_high and not growing.
Error pencil_poles(const Eigen::MatrixXd& V, double dt, double duration, double f_low, double f_high,
                   std::vector<Pole>& poles) {
  const int L = static_cast<int>(V.rows()) - 1, order = static_cast<int>(V.cols());
  const Eigen::MatrixXd X = V.topRows(L).completeOrthogonalDecomposition().solve(V.bottomRows(L));
  const Eigen::EigenSolver<Eigen::MatrixXd> pencil(X, false);
  if (pencil.info() != Eigen::Success)
    return make_error(Status::kEigenFailure, "the pencil's eigenvalues did not converge");
  for (int i = 0; i < order; ++i) {
    const std::complex<double> z = pencil.eigenvalues()[i];
    if (!(z.imag() > 0.0) || std::abs(z) < 1e-12) continue;
    const std::complex<double> s = std::log(z) / dt;
    const double f = s.imag() / (2.0 * kPi);
    if (f <= f_low || f >= f_high || -s.real() < -2.0 / duration) continue;  // no growing "modes"
    poles.push_back({-s.real(), s.imag()});
  }
  if (poles.empty())
    return make_error(Status::kNoConvergence,
                      fmt::format("no oscillatory pole between {:.3g} and {:.3g} Hz", f_low, f_high));
  return Error::ok();
}

// The strongest `max_modes` poles by their energy over the record, in every channel's own scale.
void keep_strongest(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double duration, int max_modes,
                    std::vector<Pole>& poles) {
  const Eigen::MatrixXd coef = linear_amplitudes(t, y, poles);
  for (std::size_t m = 0; m < poles.size(); ++m) {
    const double a = poles[m].a;
    const double decay = a * duration > 1e-9 ? (1.0 - std::exp(-2.0 * a * duration)) / (2.0 * a * duration) : 1.0;
    poles[m].energy = (coef.row(1 + 2 * m).squaredNorm() + coef.row(2 + 2 * m).squaredNorm()) * decay;
  }
  std::sort(poles.begin(), poles.end(), [](const Pole& a, const Pole& b) { return a.energy > b.energy; });
  if (static_cast<int>(poles.size()) > max_modes) poles.resize(max_modes);
}

// The modes of θ and β: damped frequency, damping ratio, complex and real shapes, ascending.
void fill_modes(const std::vector<double>& theta, const std::vector<std::vector<double>>& beta,
                std::vector<EstimatedMode>& modes) {
  const int K = static_cast<int>(theta.size()) / 2, channels = static_cast<int>(beta.size());
  for (int m = 0; m < K; ++m) {
    EstimatedMode& mode = modes[m];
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
  std::sort(modes.begin(), modes.end(),
            [](const EstimatedMode& a, const EstimatedMode& b) { return a.frequency_hz < b.frequency_hz; });
}

FrequencyEstimate failed(FrequencyEstimate e, const Error& error) {
  e.status = error.status;
  e.error = error.message;
  return e;
}

}  // namespace

FrequencyEstimate estimate_pencil(const OscillationRecord& record, const PencilOptions& o) {
  FrequencyEstimate e;
  e.method = "pencil";
  if (const Error bad = check_record(record)) {
    e.status = bad.status;
    e.error = bad.message;
    return e;
  }
  if (o.max_modes < 1 || o.max_modes > 20 || o.max_pencil < 8 || !(o.order_threshold > 1.0))
    return failed(
        e, {Status::kInvalidArgument, "pencil options: 1 <= max_modes <= 20, max_pencil >= 8, order_threshold > 1"});
  const int n = record.samples(), channels = record.channels();
  const double dt = record.sample_period();
  const double duration = n * dt;
  Eigen::VectorXd t(n);
  for (int i = 0; i < n; ++i) t[i] = record.t[i] - record.t[0];
  const double f_low = o.min_frequency_hz > 0.0 ? o.min_frequency_hz : 1.0 / duration;
  const double f_high = o.max_frequency_hz > 0.0 ? o.max_frequency_hz : 0.45 / dt;

  Eigen::VectorXd scale;
  const Eigen::MatrixXd y = normalised(record, scale);
  Eigen::MatrixXd V;
  std::vector<Pole> poles;
  if (const Error err = signal_subspace(y, o, V)) return failed(e, err);
  if (const Error err = pencil_poles(V, dt, duration, f_low, f_high, poles)) return failed(e, err);
  keep_strongest(t, y, duration, o.max_modes, poles);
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
  e.termination = "pencil only";
  e.modes.assign(K, EstimatedMode{});
  if (o.refine) {
    Eigen::VectorXd sigma = scale;  // per channel: its spread, then its residual noise
    DampedSinusoidFit fit;
    const Error err = fit_damped_sinusoids(t, record.y, scale, o.max_iterations, theta, beta, sigma, fit);
    e.iterations = fit.iterations;
    e.termination = fit.termination;
    if (err) {
      e.modes.clear();  // (a failed fit reports no modes)
      return failed(e, err);
    }
    for (int m = 0; m < K; ++m) {
      e.modes[m].uncertainty_hz = fit.frequency_sigma_hz[m];
      e.modes[m].damping_sigma = fit.damping_sigma[m];
    }
  }
  double total = 0.0;
  for (int c = 0; c < channels; ++c) {
    const double r = damped_sinusoid_rms(t, record.y, c, theta, beta[c], K);
    total += r * r;
  }
  e.noise_rms = std::sqrt(total / channels);
  fill_modes(theta, beta, e.modes);
  return e;
}

}  // namespace cdpr::host
