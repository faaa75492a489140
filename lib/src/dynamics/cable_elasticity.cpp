#include "cdpr/dynamics/cable_elasticity.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "cdpr/dynamics/mass_matrix.hpp"
#include "cdpr/util/at_cable_count.hpp"

namespace cdpr {
namespace {

// Every size at the robot's N, fixed at compile time (the filter runs every period of a dry run).
template <int N>
using VecK = Eigen::Matrix<double, N, 1>;
template <int N>
using MatK = Eigen::Matrix<double, N, N>;

constexpr double kMaxModalDamping = 0.95;

// B = K^{1/2} Ξ M⁻¹ Ξᵀ K^{1/2}: its eigenvectors V (columns, ascending ω, by Eigen's self-adjoint
// solver: heap-free at a fixed size) and the modes. (Warm-starting it in the last period's modes,
// where B is nearly diagonal, was tried: its Householder and QR sweeps cost as much or more.)
template <int N>
Status decompose(const Robot& robot, const CableElasticity& e, const Mat3<double>& R, const MatN6<double>& Xi,
                 const VecN<double>& l0, VecK<N>& sqrt_k, MatK<N>& V, AxialModes& out) {
  out.n = 0;
  if (Xi.rows() != N || l0.size() != N) return Status::kInvalidArgument;
  if (!Xi.allFinite() || !l0.allFinite() || !R.allFinite()) return Status::kNotFinite;
  for (int i = 0; i < N; ++i) {
    if (!(l0[i] > 0.0)) return Status::kInvalidArgument;
    sqrt_k[i] = std::sqrt(e.ea / l0[i]);
  }
  // B = K^{1/2} Ξ M⁻¹ Ξᵀ K^{1/2}, symmetrised.
  const Eigen::Matrix<double, N, 6> xi = Xi;
  const Eigen::Matrix<double, 6, N> Y = mass_matrix_solve(robot, R, Eigen::Matrix<double, 6, N>(xi.transpose()));
  MatK<N> B = sqrt_k.asDiagonal() * (xi * Y) * sqrt_k.asDiagonal();
  B = (0.5 * (B + B.transpose())).eval();
  const Eigen::SelfAdjointEigenSolver<MatK<N>> eig{B};
  if (eig.info() != Eigen::Success) return Status::kSingular;
  V = eig.eigenvectors();
  const double sqrt_m = std::sqrt(robot.mass);
  for (int j = 0; j < N; ++j) {
    const double w2 = eig.eigenvalues()[j];
    if (!(w2 > 0.0)) return Status::kSingular;  // B = K^{1/2} Ξ M⁻¹ Ξᵀ K^{1/2} is positive definite
    out.omega[j] = std::sqrt(w2);
    // 2 ζ_j ω_j = vⱼᵀ (2 ζ_c √m K^{1/2} A) vⱼ = 2 ζ_c √m ω_j² vⱼᵀ K^{-1/2} vⱼ (the projected damping).
    double q = 0.0;
    for (int i = 0; i < N; ++i) q += V(i, j) * V(i, j) / sqrt_k[i];
    out.zeta[j] = std::fmin(kMaxModalDamping, e.damping * sqrt_m * out.omega[j] * q);
  }
  out.n = N;
  return Status::kOk;
}

bool sample_ok(const ElasticSample& s, int n) {
  return s.Xi.rows() == n && s.tensions.size() == n && s.lengths.size() == n && s.rates.size() == n &&
         s.commanded.size() == n;
}

bool sample_finite(const ElasticSample& s) {
  return s.R.allFinite() && s.Xi.allFinite() && s.tensions.allFinite() && s.lengths.allFinite() &&
         s.rates.allFinite() && s.commanded.allFinite();
}

// One period h of the modal oscillators from `prev` to `next` (z, ż in and out; the tensions at next).
template <int N>
Status advance(const Robot& robot, const CableElasticity& e, const ElasticSample& prev, const ElasticSample& next,
               double h, VecN<double>& z, VecN<double>& z_dot, VecN<double>& tensions, AxialModes& modes) {
  VecK<N> sqrt_k;
  MatK<N> V;
  const Status st = decompose<N>(robot, e, next.R, next.Xi, next.commanded, sqrt_k, V, modes);
  if (st != Status::kOk) return st;
  // The forcing r(t) = K^{-1/2} τ_r + K^{1/2} w + K^{-1/2} C ẇ = a + b t + c t² over the period, in
  // y = K^{1/2} z (K^{-1/2} C = 2 ζ_c √m): τ_r linear between the samples; w = l0 − L linear between
  // them plus ½ L̈ h² θ(1 − θ) (the drive's chord against the generator's curve, L̈ = ΔL̇ / h).
  const double g = 2.0 * e.damping * std::sqrt(robot.mass);
  VecK<N> ra, rb, rc, w_dot_end;
  for (int i = 0; i < N; ++i) {
    const double w0 = prev.commanded[i] - prev.lengths[i], w1 = next.commanded[i] - next.lengths[i];
    const double bow = e.csp_drives ? 0.5 * (next.rates[i] - prev.rates[i]) * h : 0.0;
    const double chord = (w1 - w0) / h;
    ra[i] = prev.tensions[i] / sqrt_k[i] + sqrt_k[i] * w0 + g * (chord + bow / h);
    rb[i] = (next.tensions[i] - prev.tensions[i]) / (h * sqrt_k[i]) + sqrt_k[i] * (chord + bow / h) -
            g * 2.0 * bow / (h * h);
    rc[i] = -sqrt_k[i] * bow / (h * h);
    w_dot_end[i] = chord - bow / h;
  }
  const VecK<N> a = V.transpose() * ra, b = V.transpose() * rb, c = V.transpose() * rc;
  const VecK<N> y = sqrt_k.cwiseProduct(VecK<N>(z)), y_dot = sqrt_k.cwiseProduct(VecK<N>(z_dot));
  VecK<N> eta = V.transpose() * y, eta_dot = V.transpose() * y_dot;
  for (int j = 0; j < N; ++j) {
    const double w = modes.omega[j], zeta = modes.zeta[j];
    // Particular solution of η̈ + 2ζω η̇ + ω² η = ω² (a + b t + c t²): p = a' + b' t + c t².
    const double bp = b[j] - 4.0 * zeta * c[j] / w;
    const double ap = a[j] - (2.0 * c[j] + 2.0 * zeta * w * bp) / (w * w);
    // The free part, exactly (underdamped: ζ < 1 always here).
    const double e0 = eta[j] - ap, e0_dot = eta_dot[j] - bp;
    const double wd = w * std::sqrt(1.0 - zeta * zeta);
    const double decay = std::exp(-zeta * w * h), cs = std::cos(wd * h), sn = std::sin(wd * h);
    const double e1 = decay * (e0 * cs + (e0_dot + zeta * w * e0) / wd * sn);
    const double e1_dot = decay * (e0_dot * cs - (w * w * e0 + zeta * w * e0_dot) / wd * sn);
    eta[j] = e1 + ap + bp * h + c[j] * h * h;
    eta_dot[j] = e1_dot + bp + 2.0 * c[j] * h;
  }
  const VecK<N> y1 = V * eta, y1_dot = V * eta_dot;
  tensions.resize(N);
  for (int i = 0; i < N; ++i) {
    z[i] = y1[i] / sqrt_k[i];
    z_dot[i] = y1_dot[i] / sqrt_k[i];
    const double k = sqrt_k[i] * sqrt_k[i];
    // τ = K (z − w) + C (ż − ẇ), c_i = 2 ζ_c √(k_i m).
    tensions[i] = k * (z[i] - (next.commanded[i] - next.lengths[i])) + g * sqrt_k[i] * (z_dot[i] - w_dot_end[i]);
  }
  return Status::kOk;
}

}  // namespace

Status validate_elasticity(const CableElasticity& e) {
  if (!std::isfinite(e.ea) || !std::isfinite(e.damping) || !std::isfinite(e.margin)) return Status::kInvalidArgument;
  if (e.ea < 0.0 || e.damping < 0.0 || e.damping >= 1.0 || e.margin < 0.0) return Status::kInvalidArgument;
  return Status::kOk;
}

Status axial_modes(const Robot& robot, const CableElasticity& e, const Mat3<double>& R, const MatN6<double>& Xi,
                   const VecN<double>& l0, AxialModes& out) {
  out.n = 0;
  if (validate_elasticity(e) != Status::kOk || e.rigid()) return Status::kInvalidArgument;
  return at_cable_count(robot.n, [&](auto N) {
    VecK<decltype(N)::value> sqrt_k;
    MatK<decltype(N)::value> V;
    return decompose<decltype(N)::value>(robot, e, R, Xi, l0, sqrt_k, V, out);
  });
}

Status ElasticTensionFilter::reset(const Robot& robot, const CableElasticity& e, const ElasticSample& first) {
  robot_ = nullptr;
  if (validate_elasticity(e) != Status::kOk || e.rigid() || !sample_ok(first, robot.n)) return Status::kInvalidArgument;
  if (!sample_finite(first)) return Status::kNotFinite;
  const Status st = at_cable_count(robot.n, [&](auto N) {
    VecK<decltype(N)::value> sqrt_k;
    MatK<decltype(N)::value> V;
    const Status decomposed =
        decompose<decltype(N)::value>(robot, e, first.R, first.Xi, first.commanded, sqrt_k, V, modes_);
    if (decomposed != Status::kOk) return decomposed;
    // At rest on τ_r: K (z − w) = τ_r.
    z_.resize(robot.n);
    for (int i = 0; i < robot.n; ++i)
      z_[i] = first.tensions[i] / (sqrt_k[i] * sqrt_k[i]) + (first.commanded[i] - first.lengths[i]);
    return Status::kOk;
  });
  if (st != Status::kOk) return st;
  robot_ = &robot;
  e_ = e;
  prev_ = first;
  z_dot_ = VecN<double>::Zero(robot.n);
  return Status::kOk;
}

Status ElasticTensionFilter::step(double h, const ElasticSample& next, VecN<double>& tensions) {
  if (!robot_) return Status::kWrongState;
  const int n = robot_->n;
  if (!(h > 0.0) || !std::isfinite(h) || !sample_ok(next, n)) return Status::kInvalidArgument;
  if (!sample_finite(next)) return Status::kNotFinite;
  AxialModes modes;
  VecN<double> z = z_, z_dot = z_dot_;
  const Status st = at_cable_count(
      n, [&](auto N) { return advance<decltype(N)::value>(*robot_, e_, prev_, next, h, z, z_dot, tensions, modes); });
  if (st != Status::kOk) return st;  // the filter is left as it was
  z_ = z;
  z_dot_ = z_dot;
  prev_ = next;
  modes_ = modes;
  return Status::kOk;
}

}  // namespace cdpr
