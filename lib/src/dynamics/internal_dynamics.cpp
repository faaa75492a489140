#include "cdpr/dynamics/internal_dynamics.hpp"

#include "cdpr/statics/geometric_stiffness.hpp"
#include "cdpr/dynamics/mass_matrix.hpp"
#include "cdpr/model/skew.hpp"
#include "cdpr/solver/dense_solve.hpp"
#include "cdpr/statics/external_wrench.hpp"
#include "cdpr/util/at_cable_count.hpp"

namespace cdpr {

namespace {

// The terms of the platform's balance M D ζ̈ + Ξᵀτ = f − (M Ḋ + C D) ζ̇ at one state (eq. 24-25).
struct Balance {
  Vec6<double> D_dot_zeta_dot;  // Ḋζ̇
  Mat6<double> M;
  Vec6<double> v;     // D ζ̇
  Vec6<double> bias;  // f − (M Ḋ + C D) ζ̇
};

Balance balance_terms(const Robot& robot, const Vec6<double>& zeta_dot, const PoseKinematics<double>& kin) {
  Balance b;
  // Ḋζ̇ has only an angular part, Ḣ ε̇ (eq. 3).
  const Vec3<double> eps_dot = zeta_dot.tail<3>();
  const Vec3<double> H_dot_eps_dot = angular_velocity_map_rate(robot.angles, kin.trig, eps_dot) * eps_dot;
  b.D_dot_zeta_dot << 0.0, 0.0, 0.0, H_dot_eps_dot;
  b.M = mass_matrix(robot, kin.R);
  b.v << zeta_dot.head<3>(), kin.H * eps_dot;
  const Vec3<double> omega = b.v.tail<3>();
  const Vec3<double> s = kin.R * robot.com;
  Vec6<double> Cv;  // C v of eq. (25): [−m ω × (s′ × ω); ω × (I_P ω)]
  Cv.head<3>() = -robot.mass * omega.cross(Vec3<double>(s.cross(omega)));
  Cv.tail<3>() = omega.cross(Vec3<double>(b.M.bottomRightCorner<3, 3>() * omega));
  const Vec6<double> f = external_wrench(robot, kin.R);
  b.bias = f - b.M * b.D_dot_zeta_dot - Cv;
  return b;
}

// Column i of M D (D = blockdiag(I, H), eq. 3): M's own for a position, M's angular block times H's
// column for an angle.
Vec6<double> mass_times_twist_column(const Mat6<double>& M, const Mat3<double>& H, int i) {
  if (i < 3) return M.col(i);
  return M.rightCols<3>() * H.col(i - 3);
}

// ζ_d prescribed, the full balance as one 6 × 6 system in [ζ̈_f; τ],
//   [(M D)_f  Ξᵀ] [ζ̈_f; τ] = f − (M Ḋ + C D) ζ̇ − (M D)_d ζ̈_d = b.
// It holds wherever the balance is solvable, J_d singular or not: the route of last resort.
Status prescribed_full_balance(const Mat6F<double>& A_f, const Vec6<double>& b, const VecN<double>& zd_ddot,
                               bool with_tensions, const PoseKinematics<double>& kin, DynamicsOutput& out) {
  const int n = kin.n, lambda = 6 - n;
  // Run-time sizes, as solve_small takes (it dispatches to the fixed 6 × 6 route).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> A(6, 6);
  A.leftCols(lambda) = A_f;
  A.rightCols(n) = kin.Xi.transpose();
  const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> rhs = b;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> x;
  if (!solve_small(A, rhs, x)) return Status::kSingular;
  out.free_acceleration = x.head(lambda);
  out.controlled_acceleration = zd_ddot;
  if (with_tensions) out.tensions = x.tail(n);
  return Status::kOk;
}

// ζ_d prescribed: the balance projected on Ξ⊥ = D J⊥ (Ξ Ξ⊥ = 0, eq. 21-23) leaves the λ × λ system
//   Ξ⊥ᵀ (M D)_f ζ̈_f = Ξ⊥ᵀ b   (eq. 68 with ζ̈_d given),
// and the tensions follow from Ξᵀτ = b − (M D)_f ζ̈_f. At the robot's N every matrix has its size at
// compile time: J_d and M_f are at most 4 × 4 for 2-4 cables (Eigen's closed-form inverses), a
// fraction of the 6 × 6 elimination of the full balance, which stays the route where J_d or M_f is
// numerically singular.
template <int N>
Status prescribed_dynamics_n(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& zeta_dot,
                             const VecN<double>& zd_ddot, bool with_tensions, const PoseKinematics<double>& kin,
                             DynamicsOutput& out) {
  constexpr int L = 6 - N;
  using MatNL = Eigen::Matrix<double, N, L>;
  using Mat6L = Eigen::Matrix<double, 6, L>;
  const Balance c = balance_terms(robot, zeta_dot, kin);
  Vec6<double> zd = Vec6<double>::Zero();  // ζ̈ with the free entries zero
  for (int k = 0; k < N; ++k) zd[controlled.dependent_at(k)] = zd_ddot[k];
  Vec6<double> D_zd;
  D_zd << zd.head<3>(), kin.H * zd.tail<3>();
  const Vec6<double> b = c.bias - c.M * D_zd;
  Mat6L A_f;  // (M D)_f
  for (int j = 0; j < L; ++j) A_f.col(j) = mass_times_twist_column(c.M, kin.H, controlled.free_at(j));
  const Eigen::Matrix<double, N, 6> J = kin.J.template topRows<N>();
  Eigen::Matrix<double, N, N> Jd;
  MatNL Jf;
  for (int k = 0; k < N; ++k) Jd.col(k) = J.col(controlled.dependent_at(k));
  for (int j = 0; j < L; ++j) Jf.col(j) = J.col(controlled.free_at(j));
  MatNL X;  // J_d⁻¹ J_f (eq. 21)
  Eigen::Matrix<double, L, 1> zf_ddot;
  bool projected = detail::solve_fixed_impl<N>(Jd, Jf, X);
  if (projected) {
    Mat6L J_perp = Mat6L::Zero();  // eq. (22)
    for (int k = 0; k < N; ++k) J_perp.row(controlled.dependent_at(k)) = -X.row(k);
    for (int j = 0; j < L; ++j) J_perp(controlled.free_at(j), j) = 1.0;
    Mat6L Xi_perp;  // eq. (23)
    Xi_perp.template topRows<3>() = J_perp.template topRows<3>();
    Xi_perp.template bottomRows<3>() = kin.H * J_perp.template bottomRows<3>();
    const Eigen::Matrix<double, L, L> Mf = Xi_perp.transpose() * A_f;
    const Eigen::Matrix<double, L, 1> rhs = Xi_perp.transpose() * b;
    projected = detail::solve_fixed_impl<L>(Mf, rhs, zf_ddot);
  }
  if (!projected) return prescribed_full_balance(Mat6F<double>(A_f), b, zd_ddot, with_tensions, kin, out);
  if (with_tensions) {
    // Ξᵀτ = w is consistent (Ξ⊥ᵀ w = 0): τ = (Ξ Ξᵀ)⁻¹ Ξ w.
    const Eigen::Matrix<double, N, 6> Xi = kin.Xi.template topRows<N>();
    const Vec6<double> w = b - A_f * zf_ddot;
    const Eigen::Matrix<double, N, N> gram = Xi * Xi.transpose();
    const Eigen::Matrix<double, N, 1> projected_w = Xi * w;
    Eigen::Matrix<double, N, 1> tau;
    if (!detail::solve_fixed_impl<N>(gram, projected_w, tau)) return Status::kSingular;
    out.tensions = tau;
  }
  out.free_acceleration = zf_ddot;
  out.controlled_acceleration = zd_ddot;
  return Status::kOk;
}

Status prescribed_dynamics(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& zeta_dot,
                           const VecN<double>& zd_ddot, bool with_tensions, const PoseKinematics<double>& kin,
                           DynamicsOutput& out) {
  return at_cable_count(robot.n, [&](auto N) {
    return prescribed_dynamics_n<decltype(N)::value>(robot, controlled, zeta_dot, zd_ddot, with_tensions, kin, out);
  });
}

// The lengths prescribed: eq. (68) on Ξ⊥ with ζ̈_d from the lengths' second derivative, at the
// robot's N (every matrix of fixed size).
template <int N>
Status lengths_prescribed_dynamics(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& zeta_dot,
                                   const VecN<double>& prescribed, bool with_tensions,
                                   const PoseKinematics<double>& kin, const Mat6F<double>& J_perp_dynamic,
                                   const Mat6F<double>& Xi_perp_dynamic, DynamicsOutput& out) {
  constexpr int L = 6 - N;
  using VecNd = Eigen::Matrix<double, N, 1>;
  using VecL = Eigen::Matrix<double, L, 1>;
  const Balance c = balance_terms(robot, zeta_dot, kin);
  const Mat6<double>& M = c.M;
  const Eigen::Matrix<double, 6, L> J_perp = J_perp_dynamic, Xi_perp = Xi_perp_dynamic;
  // M_P = Ξ⊥ᵀ M D (eq. 66, before Pᵀ); D = blockdiag(I, H).
  const Eigen::Matrix<double, L, 6> XtM = Xi_perp.transpose() * M;
  Eigen::Matrix<double, L, 6> MP;
  MP.template leftCols<3>() = XtM.template leftCols<3>();
  MP.template rightCols<3>() = XtM.template rightCols<3>() * kin.H;
  Eigen::Matrix<double, L, L> Mf;
  Eigen::Matrix<double, L, N> Md;
  VecL rhs = Xi_perp.transpose() * c.bias;
  for (int j = 0; j < L; ++j) Mf.col(j) = MP.col(controlled.free_at(j));
  for (int k = 0; k < N; ++k) Md.col(k) = MP.col(controlled.dependent_at(k));
  // ζ̈_d = −X ζ̈_f − J_d⁻¹(J̇ζ̇ − l̈) with X = J_d⁻¹ J_f (= −(J⊥ rows of ζ_d)).
  const Eigen::Matrix<double, N, 6> Xi = kin.Xi.template topRows<N>();
  VecNd Jdot_zdot;
  for (int i = 0; i < N; ++i) Jdot_zdot[i] = unit_stiffness_form(kin.cables[i], c.v) + Xi.row(i).dot(c.D_dot_zeta_dot);
  if (prescribed.size() == N) Jdot_zdot -= prescribed;
  const Eigen::Matrix<double, N, 6> J = kin.J.template topRows<N>();
  Eigen::Matrix<double, N, N> Jd;
  for (int k = 0; k < N; ++k) Jd.col(k) = J.col(controlled.dependent_at(k));
  VecNd drift;  // J_d⁻¹ (J̇ζ̇ − l̈)
  if (!detail::solve_fixed_impl<N>(Jd, Jdot_zdot, drift)) return Status::kSingular;
  Eigen::Matrix<double, N, L> X;
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < L; ++j) X(k, j) = -J_perp(controlled.dependent_at(k), j);
  Mf -= Md * X;
  rhs += Md * drift;
  VecL zf_ddot;
  if (!detail::solve_fixed_impl<L>(Mf, rhs, zf_ddot)) return Status::kSingular;
  const VecNd zd_ddot = -X * zf_ddot - drift;
  if (with_tensions) {
    Vec6<double> zeta_ddot;
    for (int k = 0; k < N; ++k) zeta_ddot[controlled.dependent_at(k)] = zd_ddot[k];
    for (int j = 0; j < L; ++j) zeta_ddot[controlled.free_at(j)] = zf_ddot[j];
    Vec6<double> v_dot_part;  // D ζ̈
    v_dot_part << zeta_ddot.head<3>(), kin.H * zeta_ddot.tail<3>();
    const Vec6<double> wrench = c.bias - M * v_dot_part;  // = Ξᵀτ
    const Eigen::Matrix<double, N, N> gram = Xi * Xi.transpose();
    const VecNd projected = Xi * wrench;
    VecNd tau;
    if (!detail::solve_fixed_impl<N>(gram, projected, tau)) return Status::kSingular;
    out.tensions = tau;
  }
  out.free_acceleration = zf_ddot;
  out.controlled_acceleration = zd_ddot;
  return Status::kOk;
}

}  // namespace

Status internal_dynamics(const Robot& robot, const CoordinateSplit& controlled, ControlledMotion motion,
                         const Vec6<double>& zeta, const Vec6<double>& zeta_dot, const VecN<double>& prescribed,
                         bool with_tensions, PoseKinematics<double>& kin, DynamicsOutput& out, CableOutputs lengths) {
  const int n = robot.n;
  if (controlled.n != n) return Status::kInvalidArgument;
  if (motion == ControlledMotion::kPrescribed && prescribed.size() != n) return Status::kInvalidArgument;
  if (motion == ControlledMotion::kLengthsPrescribed && prescribed.size() != n && prescribed.size() != 0)
    return Status::kInvalidArgument;
  if (!zeta_dot.allFinite() || !prescribed.allFinite()) return Status::kNotFinite;
  Status st = compute_pose_kinematics(robot, zeta, kin, lengths);
  if (st != Status::kOk) return st;
  if (motion == ControlledMotion::kPrescribed)
    return prescribed_dynamics(robot, controlled, zeta_dot, prescribed, with_tensions, kin, out);
  Mat6F<double> J_perp, Xi_perp;
  st = free_motion_basis(kin, controlled, J_perp, Xi_perp);
  if (st != Status::kOk) return st;
  return internal_dynamics_at(robot, controlled, motion, zeta_dot, prescribed, with_tensions, kin, J_perp, Xi_perp,
                              out);
}

Status internal_dynamics_at(const Robot& robot, const CoordinateSplit& controlled, ControlledMotion motion,
                            const Vec6<double>& zeta_dot, const VecN<double>& prescribed, bool with_tensions,
                            const PoseKinematics<double>& kin, const Mat6F<double>& J_perp,
                            const Mat6F<double>& Xi_perp, DynamicsOutput& out) {
  const int n = robot.n, lambda = 6 - n;
  if (controlled.n != n || kin.n != n) return Status::kInvalidArgument;
  if (motion == ControlledMotion::kPrescribed && prescribed.size() != n) return Status::kInvalidArgument;
  if (motion == ControlledMotion::kLengthsPrescribed && prescribed.size() != n && prescribed.size() != 0)
    return Status::kInvalidArgument;
  if (!zeta_dot.allFinite() || !prescribed.allFinite()) return Status::kNotFinite;
  if (motion == ControlledMotion::kPrescribed)
    return prescribed_dynamics(robot, controlled, zeta_dot, prescribed, with_tensions, kin, out);
  if (J_perp.cols() != lambda || Xi_perp.cols() != lambda) return Status::kInvalidArgument;
  return at_cable_count(n, [&](auto N) {
    return lengths_prescribed_dynamics<decltype(N)::value>(robot, controlled, zeta_dot, prescribed, with_tensions, kin,
                                                           J_perp, Xi_perp, out);
  });
}

}  // namespace cdpr
