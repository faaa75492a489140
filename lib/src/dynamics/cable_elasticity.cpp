#include "cdpr/dynamics/cable_elasticity.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Jacobi>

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

// Tracking the modes from one period to the next (track_modes).
constexpr int kTrackPasses = 3;
constexpr double kTrackedAngle = 1e-5;    // rad: a pass that turned no pair more leaves them within ~1e-10
constexpr double kTrackableAngle = 1e-2;  // rad: a pair turning more is nearly degenerate: decompose
// Carrying each mode's cos, sin and exp from period to period (mode_trig): at most this change of
// ω_d h or ζ ω h, and libm's values again after this many periods (the carried ones drift by a
// rounding per period: 64 of them stay within 1e-14).
constexpr double kCarryStep = 1e-3;
constexpr int kCarryPeriods = 64;

// The last period's modes V carried to this period's B. The modes turn slowly (on Section VI's move
// about 4e-4 rad per period, at most 2e-3), so C = Vᵀ B V is diagonal but for small terms, and one
// Jacobi rotation per pair of modes, all from the same C (Eigen's makeJacobi for each 2 × 2 block),
// squares what is left: two passes bring the modes to rounding, for a quarter of the cost of Eigen's
// tridiagonal QR from scratch. λ: from the last pass's C to second order (exact to its angle cubed).
// false when a pass turns a pair by more than kTrackableAngle (two frequencies close: the rotation
// is then not small), when kTrackPasses do not converge or when the order of ω changed: the caller
// then decomposes B from scratch; V is then not meaningful.
template <int N>
bool track_modes(const MatK<N>& B, MatK<N>& V, VecK<N>& lambda) {
  for (int pass = 0; pass < kTrackPasses; ++pass) {
    const MatK<N> C = V.transpose() * (B * V);
    lambda = C.diagonal();
    VecK<N> second = VecK<N>::Zero();  // λ to second order in the angles: λ_p += C_pq² / (C_pp − C_qq)
    double largest = 0.0;              // the largest first-order angle |C_pq / (C_qq − C_pp)| of the pass
    for (int p = 0; p + 1 < N; ++p) {
      for (int q = p + 1; q < N; ++q) {
        const double inv_gap = 1.0 / (C(q, q) - C(p, p));
        const double angle = std::abs(C(p, q) * inv_gap);
        if (!(angle <= kTrackableAngle)) return false;  // also NaN: equal frequencies
        largest = angle > largest ? angle : largest;
        const double shift = C(p, q) * C(p, q) * inv_gap;
        second[p] -= shift;
        second[q] += shift;
        Eigen::JacobiRotation<double> J;
        J.makeJacobi(C, p, q);
        const VecK<N> vp = V.col(p), vq = V.col(q);  // V ← V J (Eigen's applyOnTheRight, unrolled)
        V.col(p) = J.c() * vp - J.s() * vq;
        V.col(q) = J.s() * vp + J.c() * vq;
      }
    }
    if (largest <= kTrackedAngle) {
      lambda += second;
      for (int j = 0; j + 1 < N; ++j)
        if (!(lambda[j] <= lambda[j + 1])) return false;
      return true;
    }
  }
  return false;
}

// B = K^{1/2} Ξ M⁻¹ Ξᵀ K^{1/2}: its eigenvectors V (columns, ascending ω) and the modes. warm: V holds
// the modes at the last sample, and they are tracked to this one (track_modes); else, or when they
// cannot be, Eigen's self-adjoint solver (heap-free at a fixed size). warm out: whether tracked. The inputs are checked
// by the callers. (Warm-starting Eigen's solver in the last period's modes, where B is nearly diagonal, was tried: its
// Householder and QR sweeps cost as much or more.)
template <int N>
Status decompose(const Robot& robot, const CableElasticity& e, const Mat3<double>& R, const MatN6<double>& Xi,
                 const VecN<double>& l0, bool& warm, VecK<N>& sqrt_k, VecK<N>& inv_sqrt_k, MatK<N>& V,
                 AxialModes& out) {
  out.n = 0;
  if (Xi.rows() != N || l0.size() != N) return Status::kInvalidArgument;
  const VecK<N> l = l0;
  if (!(l.minCoeff() > 0.0)) return Status::kInvalidArgument;  // the callers checked it finite
  sqrt_k = (e.ea * l.cwiseInverse()).cwiseSqrt();              // k_i = EA / l0_i
  inv_sqrt_k = sqrt_k.cwiseInverse();
  // B = K^{1/2} Ξ M⁻¹ Ξᵀ K^{1/2}, symmetrised.
  MatK<N> B = sqrt_k.asDiagonal() * cable_inverse_mass<double, N>(robot, R, Xi) * sqrt_k.asDiagonal();
  B = (0.5 * (B + B.transpose())).eval();
  VecK<N> lambda;
  warm = warm && track_modes<N>(B, V, lambda);
  if (!warm) {
    const Eigen::SelfAdjointEigenSolver<MatK<N>> eig{B};
    if (eig.info() != Eigen::Success) return Status::kSingular;
    V = eig.eigenvectors();
    lambda = eig.eigenvalues();
  }
  const double sqrt_m = std::sqrt(robot.mass);
  for (int j = 0; j < N; ++j) {
    const double w2 = lambda[j];
    if (!(w2 > 0.0)) return Status::kSingular;  // B = K^{1/2} Ξ M⁻¹ Ξᵀ K^{1/2} is positive definite
    out.omega[j] = std::sqrt(w2);
    // 2 ζ_j ω_j = vⱼᵀ (2 ζ_c √m K^{1/2} A) vⱼ = 2 ζ_c √m ω_j² vⱼᵀ K^{-1/2} vⱼ (the projected damping).
    const double q = V.col(j).cwiseAbs2().dot(inv_sqrt_k);
    const double zeta = e.damping * sqrt_m * out.omega[j] * q;
    out.zeta[j] = zeta < kMaxModalDamping ? zeta : kMaxModalDamping;
  }
  out.n = N;
  return Status::kOk;
}

bool sample_ok(const ElasticSample& s, int n) {
  return s.Xi.rows() == n && s.tensions.size() == n && s.lengths.size() == n && s.rates.size() == n &&
         s.commanded.size() == n;
}

// A sum is finite exactly when each term is (a NaN or an infinity in any makes it not), short of
// overflow beyond 1e308, which no sample of a robot comes near: one pass over the numbers instead of
// a test of each.
bool sample_finite(const ElasticSample& s, int n) {
  double sum = s.R.sum();
  for (int i = 0; i < n; ++i) {
    sum += s.tensions[i] + s.lengths[i] + s.rates[i] + s.commanded[i];
    for (int k = 0; k < 6; ++k) sum += s.Xi(i, k);
  }
  return std::isfinite(sum);
}

// cos, sin (ω_d h) and exp(−ζ ω h) of mode j this period: from the last period's by the
// angle-addition formulas when `carry_on` and the mode changed by at most kCarryStep (the series of
// the change's cos, sin and exp below, to the terms under 1e-20), else from libm.
template <class Carry>
void mode_trig(Carry& carry, int j, double angle, double rate, bool carry_on) {
  const double d = angle - carry.angle[j], x = rate - carry.rate[j];
  if (carry_on && std::abs(d) <= kCarryStep && std::abs(x) <= kCarryStep) {
    constexpr double k12 = 1.0 / 12.0, k6 = 1.0 / 6.0, k20 = 1.0 / 20.0, k3 = 1.0 / 3.0, k5 = 0.2;
    const double d2 = d * d;
    const double cos_d = 1.0 - 0.5 * d2 * (1.0 - d2 * k12), sin_d = d * (1.0 - d2 * k6 * (1.0 - d2 * k20));
    const double cs = carry.cs[j] * cos_d - carry.sn[j] * sin_d, sn = carry.sn[j] * cos_d + carry.cs[j] * sin_d;
    carry.cs[j] = cs;
    carry.sn[j] = sn;
    carry.decay[j] *= 1.0 - x * (1.0 - 0.5 * x * (1.0 - x * k3 * (1.0 - 0.25 * x * (1.0 - x * k5))));  // exp(−x)
  } else {
    carry.cs[j] = std::cos(angle);
    carry.sn[j] = std::sin(angle);
    carry.decay[j] = std::exp(-rate);
  }
  carry.angle[j] = angle;
  carry.rate[j] = rate;
}

// One period h of the modal oscillators from `prev` to `next` (z, ż in and out; the tensions at next;
// V: the modes at prev in, at next out).
template <int N, class Start, class Carry>
Status propagate_modes(const Robot& robot, const CableElasticity& e, const Start& prev, const ElasticSample& next,
                       double h, MatK<N>& V, VecN<double>& z, VecN<double>& z_dot, VecN<double>& tensions,
                       AxialModes& modes, Carry& carry) {
  VecK<N> sqrt_k, inv_sqrt_k;
  bool tracked = true;
  const Status st = decompose<N>(robot, e, next.R, next.Xi, next.commanded, tracked, sqrt_k, inv_sqrt_k, V, modes);
  if (st != Status::kOk) return st;
  const bool carry_on = tracked && carry.periods >= 0 && carry.periods < kCarryPeriods;
  // The forcing r(t) = K^{-1/2} τ_r + K^{1/2} w + K^{-1/2} C ẇ = a + b t + c t² over the period, in
  // y = K^{1/2} z (K^{-1/2} C = 2 ζ_c √m): τ_r linear between the samples; w = l0 − L linear between
  // them plus ½ L̈ h² θ(1 − θ) (the drive's chord against the generator's curve, L̈ = ΔL̇ / h).
  // (Reciprocals once: a division costs several multiplications.)
  const double g = 2.0 * e.damping * std::sqrt(robot.mass), inv_h = 1.0 / h;
  VecK<N> ra, rb, rc, w_dot_end;
  for (int i = 0; i < N; ++i) {
    const double w0 = prev.commanded[i] - prev.lengths[i], w1 = next.commanded[i] - next.lengths[i];
    const double bow_rate = e.csp_drives ? 0.5 * (next.rates[i] - prev.rates[i]) : 0.0;  // the bow ½ L̈ h² over h
    const double chord = (w1 - w0) * inv_h;
    ra[i] = prev.tensions[i] * inv_sqrt_k[i] + sqrt_k[i] * w0 + g * (chord + bow_rate);
    rb[i] = (next.tensions[i] - prev.tensions[i]) * inv_h * inv_sqrt_k[i] + sqrt_k[i] * (chord + bow_rate) -
            g * 2.0 * bow_rate * inv_h;
    rc[i] = -sqrt_k[i] * bow_rate * inv_h;
    w_dot_end[i] = chord - bow_rate;
  }
  const VecK<N> a = V.transpose() * ra, b = V.transpose() * rb, c = V.transpose() * rc;
  const VecK<N> y = sqrt_k.cwiseProduct(VecK<N>(z)), y_dot = sqrt_k.cwiseProduct(VecK<N>(z_dot));
  VecK<N> eta = V.transpose() * y, eta_dot = V.transpose() * y_dot;
  for (int j = 0; j < N; ++j) {
    const double w = modes.omega[j], zeta = modes.zeta[j], inv_w = 1.0 / w;
    // Particular solution of η̈ + 2ζω η̇ + ω² η = ω² (a + b t + c t²): p = a' + b' t + c t².
    const double bp = b[j] - 4.0 * zeta * c[j] * inv_w;
    const double ap = a[j] - (2.0 * c[j] + 2.0 * zeta * w * bp) * inv_w * inv_w;
    // The free part, exactly (underdamped: ζ < 1 always here).
    const double e0 = eta[j] - ap, e0_dot = eta_dot[j] - bp;
    const double wd = w * std::sqrt(1.0 - zeta * zeta), inv_wd = 1.0 / wd;
    mode_trig(carry, j, wd * h, zeta * w * h, carry_on);
    const double decay = carry.decay[j], cs = carry.cs[j], sn = carry.sn[j];
    const double e1 = decay * (e0 * cs + (e0_dot + zeta * w * e0) * inv_wd * sn);
    const double e1_dot = decay * (e0_dot * cs - (w * w * e0 + zeta * w * e0_dot) * inv_wd * sn);
    eta[j] = e1 + ap + bp * h + c[j] * h * h;
    eta_dot[j] = e1_dot + bp + 2.0 * c[j] * h;
  }
  carry.periods = carry_on ? carry.periods + 1 : 0;
  const VecK<N> y1 = V * eta, y1_dot = V * eta_dot;
  tensions.resize(N);
  for (int i = 0; i < N; ++i) {
    z[i] = y1[i] * inv_sqrt_k[i];
    z_dot[i] = y1_dot[i] * inv_sqrt_k[i];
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
  if (!Xi.allFinite() || !l0.allFinite() || !R.allFinite()) return Status::kNotFinite;
  return at_cable_count(robot.n, [&](auto N) {
    VecK<decltype(N)::value> sqrt_k, inv_sqrt_k;
    MatK<decltype(N)::value> V;
    bool warm = false;
    return decompose<decltype(N)::value>(robot, e, R, Xi, l0, warm, sqrt_k, inv_sqrt_k, V, out);
  });
}

Status ElasticTensionFilter::reset(const Robot& robot, const CableElasticity& e, const ElasticSample& first) {
  robot_ = nullptr;
  if (validate_elasticity(e) != Status::kOk || e.rigid() || !sample_ok(first, robot.n)) return Status::kInvalidArgument;
  if (!sample_finite(first, robot.n)) return Status::kNotFinite;
  const Status st = at_cable_count(robot.n, [&](auto N) {
    VecK<decltype(N)::value> sqrt_k, inv_sqrt_k;
    MatK<decltype(N)::value> V;
    bool warm = false;
    const Status decomposed = decompose<decltype(N)::value>(robot, e, first.R, first.Xi, first.commanded, warm, sqrt_k,
                                                            inv_sqrt_k, V, modes_);
    if (decomposed != Status::kOk) return decomposed;
    modes_v_ = V;
    // At rest on τ_r: K (z − w) = τ_r.
    z_.resize(robot.n);
    for (int i = 0; i < robot.n; ++i)
      z_[i] = first.tensions[i] / (sqrt_k[i] * sqrt_k[i]) + (first.commanded[i] - first.lengths[i]);
    return Status::kOk;
  });
  if (st != Status::kOk) return st;
  robot_ = &robot;
  e_ = e;
  prev_ = Start::of(first);
  z_dot_ = VecN<double>::Zero(robot.n);
  carry_ = Carry{};
  return Status::kOk;
}

Status ElasticTensionFilter::process(double h, const ElasticSample& next, VecN<double>& tensions) {
  if (!robot_) return Status::kWrongState;
  const int n = robot_->n;
  if (!(h > 0.0) || !std::isfinite(h) || !sample_ok(next, n)) return Status::kInvalidArgument;
  if (!sample_finite(next, n)) return Status::kNotFinite;
  AxialModes modes;
  VecN<double> z = z_, z_dot = z_dot_;
  const Status st = at_cable_count(n, [&](auto N) {
    MatK<decltype(N)::value> V = modes_v_;
    const Status advanced =
        propagate_modes<decltype(N)::value>(*robot_, e_, prev_, next, h, V, z, z_dot, tensions, modes, carry_);
    if (advanced == Status::kOk) modes_v_ = V;
    return advanced;
  });
  if (st != Status::kOk) return st;  // the filter is left as it was
  z_ = z;
  z_dot_ = z_dot;
  prev_ = Start::of(next);
  modes_ = modes;
  return Status::kOk;
}

}  // namespace cdpr
