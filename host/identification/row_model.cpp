#include "cdpr/host/identification/row_model.hpp"

#include <algorithm>
#include <cmath>

#include <ceres/jet.h>
#include <Eigen/Dense>

#include "cdpr/dynamics/free_motion.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/statics/equilibrium.hpp"
#include "cdpr/statics/hanging_guess.hpp"

namespace cdpr::host {
namespace {

constexpr int kJet = 16;
using Jet = ceres::Jet<double, kJet>;

}  // namespace

Vec6<double> row_initial_guess(const Robot& full, const ExperimentRow& row) {
  if (row.has_guess) return row.pose;
  Robot sub;
  VecN<double> l;
  std::vector<double> zero(full.n, 0.0);
  Vec6<double> g = Vec6<double>::Zero();
  if (row_robot<double>(full, zero.data(), row, sub, l) == Status::kOk) hanging_pose_guess(sub, l, g);
  return g;
}

Status solve_row(const Robot& base, const ParameterLayout& L, const double* flat, const ExperimentRow& row,
                 const Vec6<double>& guess, RowModel& out) {
  Robot full, sub;
  std::vector<double> offsets(base.n);
  apply_parameters<double>(base, L, flat, full, offsets.data());
  VecN<double> lengths;
  Status st = row_robot<double>(full, offsets.data(), row, sub, lengths);
  if (st != Status::kOk) return st;
  if (!validate_robot(sub).ok()) return Status::kInvalidRobot;
  st = analyse_at_lengths(sub, lengths, guess, AnalysisOptions{}, out.analysis);
  if (st != Status::kOk) return st;
  if (!out.analysis.modal.stable) return Status::kUnstable;
  const int lambda = out.analysis.modal.lambda;
  out.f.resize(lambda);
  for (int j = 0; j < lambda; ++j) out.f[j] = out.analysis.modal.frequencies_hz[j];
  return Status::kOk;
}

Status row_jacobian(const Robot& base, const ParameterLayout& L, const double* flat, const ExperimentRow& row,
                    RowModel& out) {
  const EquilibriumAnalysis& a = out.analysis;
  const int n = row.n_cables, lambda = a.modal.lambda, P = L.total;
  out.df.setZero(lambda, P);
  out.dpose.setZero(6, P);
  out.dtensions.setZero(n, P);
  // The left eigenvectors, normalised ψᵀ M⊥ γ = 1 (ψ = γ in the symmetric case).
  const MatFF<double>& M = a.free_motion.M_perp;
  const MatFF<double>& K = a.free_motion.K_perp;
  Eigen::MatrixXd psi(lambda, lambda);
  for (int j = 0; j < lambda; ++j) {
    const Eigen::VectorXd g = a.modal.modes.col(j).head(lambda);
    Eigen::VectorXd left = g;
    if (!a.modal.symmetric) {
      const Eigen::MatrixXd A = (K - a.modal.omega_squared[j] * M).transpose();
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
      left = svd.matrixV().col(lambda - 1);
    }
    psi.col(j) = left / left.dot(M * g);
  }
  std::vector<double> flat_copy(flat, flat + P);
  for (int c0 = 0; c0 < P; c0 += kJet) {
    std::vector<Jet> p(P);
    for (int k = 0; k < P; ++k) {
      p[k] = Jet(flat_copy[k]);
      if (k >= c0 && k < c0 + kJet) p[k].v[k - c0] = 1.0;
    }
    RobotT<Jet> full, sub;
    std::vector<Jet> offsets(base.n);
    apply_parameters<Jet>(base, L, p.data(), full, offsets.data());
    VecN<Jet> lengths;
    Status st = row_robot<Jet>(full, offsets.data(), row, sub, lengths);
    if (st != Status::kOk) return st;
    // One Newton step of the lengths problem in Jets from the converged solution (implicit function).
    PoseKinematics<Jet> kin;
    const Jet W = detail::force_scale(sub);
    detail::LengthsProblem<Jet> problem{sub, lengths, kin, W};
    VecU<Jet> x(6 + n), r;
    for (int k = 0; k < 6; ++k) x[k] = Jet(a.pose[k]);
    for (int i = 0; i < n; ++i) x[6 + i] = Jet(a.tensions[i] / W.a);
    MatUU<Jet> Jm;
    st = problem.evaluate(x, r, Jm);
    if (st != Status::kOk) return st;
    Eigen::MatrixXd Jv(6 + n, 6 + n);
    for (int i = 0; i < 6 + n; ++i)
      for (int k = 0; k < 6 + n; ++k) Jv(i, k) = Jm(i, k).a;
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Jv);
    Eigen::MatrixXd dr(6 + n, kJet);
    for (int i = 0; i < 6 + n; ++i) dr.row(i) = r[i].v.transpose();
    const Eigen::MatrixXd dx = -lu.solve(dr);
    for (int i = 0; i < 6 + n; ++i) x[i].v = dx.row(i).transpose();
    Vec6<Jet> zeta;
    for (int k = 0; k < 6; ++k) zeta[k] = x[k];
    st = compute_pose_kinematics(sub, zeta, kin);
    if (st != Status::kOk) return st;
    VecN<Jet> tau(n);
    for (int i = 0; i < n; ++i) tau[i] = x[6 + i] * W;
    FreeMotion<Jet> fm;
    st = free_motion_matrices(sub, kin, tau, a.free_motion.split, fm);
    if (st != Status::kOk) return st;
    const int width = std::min(kJet, P - c0);
    for (int j = 0; j < lambda; ++j) {
      // dλ = ψᵀ(dK − λ dM)γ: the derivative part of ψᵀ(K − λM)γ with ψ, γ, λ held.
      const double lam = a.modal.omega_squared[j];
      Jet s(0.0);
      for (int u = 0; u < lambda; ++u)
        for (int v = 0; v < lambda; ++v)
          s += psi(u, j) * (fm.K_perp(u, v) - lam * fm.M_perp(u, v)) * a.modal.modes(v, j);
      const double f = out.f[j];
      // f = √λ / 2π: df = dλ / (8π² f).
      for (int k = 0; k < width; ++k) out.df(j, c0 + k) = s.v[k] / (8.0 * kPi * kPi * f);
    }
    for (int k = 0; k < width; ++k) {
      for (int q = 0; q < 6; ++q) out.dpose(q, c0 + k) = x[q].v[k];
      for (int i = 0; i < n; ++i) out.dtensions(i, c0 + k) = tau[i].v[k];
    }
  }
  return Status::kOk;
}

}  // namespace cdpr::host
