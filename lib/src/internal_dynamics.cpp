#include "cdpr/dynamics/internal_dynamics.hpp"

#include "cdpr/dynamics/geometric_stiffness.hpp"
#include "cdpr/dynamics/mass_matrix.hpp"
#include "cdpr/model/skew.hpp"
#include "cdpr/solver/dense_solve.hpp"
#include "cdpr/statics/external_wrench.hpp"

namespace cdpr {

Status internal_dynamics(const Robot& robot, const CoordinateSplit& controlled, ControlledMotion motion,
                         const Vec6<double>& zeta, const Vec6<double>& zeta_dot,
                         const VecN<double>& controlled_acceleration, bool with_tensions, PoseKinematics<double>& kin,
                         DynamicsOutput& out) {
  const int n = robot.n, lambda = 6 - n;
  if (controlled.n != n) return Status::kInvalidArgument;
  if (motion == ControlledMotion::kPrescribed && controlled_acceleration.size() != n) return Status::kInvalidArgument;
  if (!zeta_dot.allFinite() || !controlled_acceleration.allFinite()) return Status::kNotFinite;
  Status st = compute_pose_kinematics(robot, zeta, kin);
  if (st != Status::kOk) return st;
  Mat6F<double> J_perp, Xi_perp;
  st = free_motion_basis(kin, controlled, J_perp, Xi_perp);
  if (st != Status::kOk) return st;

  const Mat6<double> D = twist_map(kin.H);
  const Vec3<double> eps_dot = zeta_dot.tail<3>();
  Mat6<double> D_dot = Mat6<double>::Zero();
  D_dot.bottomRightCorner<3, 3>() = angular_velocity_map_rate(robot.angles, Vec3<double>(zeta.tail<3>()), eps_dot);
  const Mat6<double> M = mass_matrix(robot, kin.R);
  const Vec6<double> v = D * zeta_dot;
  const Vec3<double> omega = v.tail<3>();
  const Mat3<double> s = skew(Vec3<double>(kin.R * robot.com));
  const Mat3<double> w = skew(omega);
  Vec6<double> Cv;  // C v of eq. (25)
  Cv.head<3>() = -robot.mass * w * s * omega;
  Cv.tail<3>() = w * M.bottomRightCorner<3, 3>() * omega;
  const Vec6<double> f = external_wrench(robot, kin.R);
  const Vec6<double> bias = f - M * (D_dot * zeta_dot) - Cv;  // f − (M Ḋ + C D) ζ̇

  const Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxFree, 6> MP = Xi_perp.transpose() * M * D;  // before Pᵀ
  MatFF<double> Mf(lambda, lambda);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFree, kMaxCables> Md(lambda, n);
  VecF<double> rhs = Xi_perp.transpose() * bias;
  for (int j = 0; j < lambda; ++j) Mf.col(j) = MP.col(controlled.free_at(j));
  for (int k = 0; k < n; ++k) Md.col(k) = MP.col(controlled.dependent_at(k));
  if (motion == ControlledMotion::kPrescribed) {
    rhs -= Md * controlled_acceleration;
    out.controlled_acceleration = controlled_acceleration;
  } else {
    // ζ̈_d = −X ζ̈_f − J_d⁻¹ J̇ζ̇ with X = J_d⁻¹ J_f (= −(J⊥ rows of ζ_d)).
    VecN<double> Jdot_zdot(n);
    for (int i = 0; i < n; ++i) {
      VecN<double> unit = VecN<double>::Zero(n);
      unit[i] = 1.0;
      const Mat6<double> Ki = geometric_stiffness(kin, unit);
      Jdot_zdot[i] = v.dot(Ki * v) + kin.Xi.row(i).dot(D_dot * zeta_dot);
    }
    MatNN<double> Jd(n, n);
    for (int k = 0; k < n; ++k) Jd.col(k) = kin.J.col(controlled.dependent_at(k));
    const Eigen::FullPivLU<MatNN<double>> jlu = rank_revealing_lu(Jd);
    if (!jlu.isInvertible()) return Status::kSingular;
    const VecN<double> drift = jlu.solve(Jdot_zdot);        // J_d⁻¹ J̇ζ̇
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCables, kMaxFree> X(n, lambda);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < lambda; ++j) X(k, j) = -J_perp(controlled.dependent_at(k), j);
    Mf -= Md * X;
    rhs += Md * drift;
    const Eigen::FullPivLU<MatFF<double>> lu = rank_revealing_lu(Mf);
    if (!lu.isInvertible()) return Status::kSingular;
    out.free_acceleration = lu.solve(rhs);
    out.controlled_acceleration = -X * out.free_acceleration - drift;
  }
  if (motion == ControlledMotion::kPrescribed) {
    const Eigen::FullPivLU<MatFF<double>> lu = rank_revealing_lu(Mf);
    if (!lu.isInvertible()) return Status::kSingular;
    out.free_acceleration = lu.solve(rhs);
  }

  if (with_tensions) {
    Vec6<double> zeta_ddot;
    for (int k = 0; k < n; ++k) zeta_ddot[controlled.dependent_at(k)] = out.controlled_acceleration[k];
    for (int j = 0; j < lambda; ++j) zeta_ddot[controlled.free_at(j)] = out.free_acceleration[j];
    const Vec6<double> wrench = bias - M * (D * zeta_ddot);  // = Ξᵀτ
    const MatNN<double> gram = kin.Xi * kin.Xi.transpose();
    const Eigen::FullPivLU<MatNN<double>> g = rank_revealing_lu(gram);
    if (!g.isInvertible()) return Status::kSingular;
    const VecN<double> projected = kin.Xi * wrench;
    out.tensions = g.solve(projected);
  }
  return Status::kOk;
}

}  // namespace cdpr
