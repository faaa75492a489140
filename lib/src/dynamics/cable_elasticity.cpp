#include "cdpr/dynamics/cable_elasticity.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "cdpr/dynamics/mass_matrix.hpp"

namespace cdpr {
namespace {

// The eigen decomposition of the symmetric positive definite n × n matrix B by Eigen's self-adjoint
// solver on a fixed-size copy (heap-free at fixed sizes; the two-sided Jacobi SVD it replaced cost
// several times more): eigenvalues ascending, eigenvectors as columns.
template <int N>
bool symmetric_eigen(const MatNN<double>& B, VecN<double>& w2, MatNN<double>& V) {
  using Square = Eigen::Matrix<double, N, N>;
  const Eigen::SelfAdjointEigenSolver<Square> eig{Square(B)};
  if (eig.info() != Eigen::Success) return false;
  w2 = eig.eigenvalues();
  V = eig.eigenvectors();
  return true;
}

bool symmetric_eigen(const MatNN<double>& B, VecN<double>& w2, MatNN<double>& V) {
  switch (B.rows()) {
    case 2:
      return symmetric_eigen<2>(B, w2, V);
    case 3:
      return symmetric_eigen<3>(B, w2, V);
    case 4:
      return symmetric_eigen<4>(B, w2, V);
    case 5:
      return symmetric_eigen<5>(B, w2, V);
    default:
      return false;
  }
}

constexpr double kMaxModalDamping = 0.95;

// B = K^{1/2} Ξ M⁻¹ Ξᵀ K^{1/2}: its eigenvectors V (columns, ascending ω) and the modes.
Status decompose(const Robot& robot, const CableElasticity& e, const Mat3<double>& R, const MatN6<double>& Xi,
                 const VecN<double>& l0, VecN<double>& sqrt_k, MatNN<double>& V, AxialModes& out) {
  const int n = robot.n;
  out.n = 0;
  if (Xi.rows() != n || l0.size() != n) return Status::kInvalidArgument;
  if (!Xi.allFinite() || !l0.allFinite() || !R.allFinite()) return Status::kNotFinite;
  sqrt_k.resize(n);
  for (int i = 0; i < n; ++i) {
    if (!(l0[i] > 0.0)) return Status::kInvalidArgument;
    sqrt_k[i] = std::sqrt(e.ea / l0[i]);
  }
  // Y = M⁻¹ Ξᵀ column by column in closed form; B = K^{1/2} Ξ Y K^{1/2}, symmetrised.
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxCables> Y(6, n);
  for (int i = 0; i < n; ++i) Y.col(i) = mass_matrix_solve(robot, R, Vec6<double>(Xi.row(i).transpose()));
  MatNN<double> B = sqrt_k.asDiagonal() * (Xi * Y) * sqrt_k.asDiagonal();
  B = (0.5 * (B + B.transpose())).eval();
  VecN<double> eigenvalues;
  if (!symmetric_eigen(B, eigenvalues, V)) return Status::kSingular;
  const double sqrt_m = std::sqrt(robot.mass);
  for (int j = 0; j < n; ++j) {
    const double w2 = eigenvalues[j];
    if (!(w2 > 0.0)) return Status::kSingular;  // B = K^{1/2} Ξ M⁻¹ Ξᵀ K^{1/2} is positive definite
    out.omega[j] = std::sqrt(w2);
    // 2 ζ_j ω_j = vⱼᵀ (2 ζ_c √m K^{1/2} A) vⱼ = 2 ζ_c √m ω_j² vⱼᵀ K^{-1/2} vⱼ (the projected damping).
    double q = 0.0;
    for (int i = 0; i < n; ++i) q += V(i, j) * V(i, j) / sqrt_k[i];
    out.zeta[j] = std::fmin(kMaxModalDamping, e.damping * sqrt_m * out.omega[j] * q);
  }
  out.n = n;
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
  VecN<double> sqrt_k;
  MatNN<double> V;
  return decompose(robot, e, R, Xi, l0, sqrt_k, V, out);
}

Status ElasticTensionFilter::reset(const Robot& robot, const CableElasticity& e, const ElasticSample& first) {
  robot_ = nullptr;
  if (validate_elasticity(e) != Status::kOk || e.rigid() || !sample_ok(first, robot.n)) return Status::kInvalidArgument;
  if (!sample_finite(first)) return Status::kNotFinite;
  VecN<double> sqrt_k;
  MatNN<double> V;
  const Status st = decompose(robot, e, first.R, first.Xi, first.commanded, sqrt_k, V, modes_);
  if (st != Status::kOk) return st;
  robot_ = &robot;
  e_ = e;
  prev_ = first;
  // At rest on τ_r: K (z − w) = τ_r.
  z_.resize(robot.n);
  for (int i = 0; i < robot.n; ++i)
    z_[i] = first.tensions[i] / (sqrt_k[i] * sqrt_k[i]) + (first.commanded[i] - first.lengths[i]);
  z_dot_ = VecN<double>::Zero(robot.n);
  return Status::kOk;
}

Status ElasticTensionFilter::step(double h, const ElasticSample& next, VecN<double>& tensions) {
  if (!robot_) return Status::kWrongState;
  const int n = robot_->n;
  if (!(h > 0.0) || !std::isfinite(h) || !sample_ok(next, n)) return Status::kInvalidArgument;
  if (!sample_finite(next)) return Status::kNotFinite;
  VecN<double> sqrt_k;
  MatNN<double> V;
  AxialModes modes;
  const Status st = decompose(*robot_, e_, next.R, next.Xi, next.commanded, sqrt_k, V, modes);
  if (st != Status::kOk) return st;

  // The forcing r(t) = K^{-1/2} τ_r + K^{1/2} w + K^{-1/2} C ẇ = a + b t + c t² over the period, in
  // y = K^{1/2} z (K^{-1/2} C = 2 ζ_c √m): τ_r linear between the samples; w = l0 − L linear between
  // them plus ½ L̈ h² θ(1 − θ) (the drive's chord against the generator's curve, L̈ = ΔL̇ / h).
  const double g = 2.0 * e_.damping * std::sqrt(robot_->mass);
  VecN<double> ra(n), rb(n), rc(n), w_dot_end(n);
  for (int i = 0; i < n; ++i) {
    const double w0 = prev_.commanded[i] - prev_.lengths[i], w1 = next.commanded[i] - next.lengths[i];
    const double bow = e_.csp_drives ? 0.5 * (next.rates[i] - prev_.rates[i]) * h : 0.0;
    const double chord = (w1 - w0) / h;
    ra[i] = prev_.tensions[i] / sqrt_k[i] + sqrt_k[i] * w0 + g * (chord + bow / h);
    rb[i] = (next.tensions[i] - prev_.tensions[i]) / (h * sqrt_k[i]) + sqrt_k[i] * (chord + bow / h) -
            g * 2.0 * bow / (h * h);
    rc[i] = -sqrt_k[i] * bow / (h * h);
    w_dot_end[i] = chord - bow / h;
  }
  const VecN<double> a = V.transpose() * ra, b = V.transpose() * rb, c = V.transpose() * rc;
  const VecN<double> y = sqrt_k.cwiseProduct(z_), y_dot = sqrt_k.cwiseProduct(z_dot_);
  VecN<double> eta = V.transpose() * y, eta_dot = V.transpose() * y_dot;
  for (int j = 0; j < n; ++j) {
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
  const VecN<double> y1 = V * eta, y1_dot = V * eta_dot;
  tensions.resize(n);
  for (int i = 0; i < n; ++i) {
    z_[i] = y1[i] / sqrt_k[i];
    z_dot_[i] = y1_dot[i] / sqrt_k[i];
    const double k = sqrt_k[i] * sqrt_k[i];
    // τ = K (z − w) + C (ż − ẇ), c_i = 2 ζ_c √(k_i m).
    tensions[i] = k * (z_[i] - (next.commanded[i] - next.lengths[i])) + g * sqrt_k[i] * (z_dot_[i] - w_dot_end[i]);
  }
  prev_ = next;
  modes_ = modes;
  return Status::kOk;
}

}  // namespace cdpr
