// The split of the pose into n dependent and λ = 6 − n free coordinates by a permutation P (eq. 13),
// and the free-motion bases J⊥ (eq. 21-22) and Ξ⊥ = D J⊥ (eq. 23).
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/solver/dense_solve.hpp"
#include "cdpr/status.hpp"
#include "cdpr/util/at_cable_count.hpp"

namespace cdpr {

// P as index lists: ζ_P = Pζ = [ζ_d; ζ_f] with ζ_d = ζ[order[0..n−1]], ζ_f = ζ[order[n..5]].
struct CoordinateSplit {
  int n = 0;
  int order[6] = {0, 1, 2, 3, 4, 5};
  int dependent_at(int k) const { return order[k]; }
  int free_at(int j) const { return order[n + j]; }
  int free_count() const { return 6 - n; }
};

// The name of pose coordinate `index` (0..5): "x", "y", "z", "e1", "e2", "e3" ("?" otherwise).
const char* coordinate_name(int index);
// The index of a coordinate named so (or given as a digit 0..5), or -1.
int coordinate_index(const char* name);

// A split from the n dependent indices given (ascending or not); the free ones follow in ascending
// order. Refuses repeated or out-of-range indices.
Status make_split(int n, const int* dependent, CoordinateSplit& split);

// The controlled coordinates a task usually gives for n cables: 2 → x z (with two cables P hangs
// near the vertical plane of the cables, so x and y are not independent at rest), 3 → x y z,
// 4 → x y z ε3 (the paper's Section VI), 5 → x y z ε2 ε3.
Status default_controlled_split(int n, CoordinateSplit& split);

// The split whose J_d is best conditioned at this pose: it maximises |det J_d| / Π‖columns‖
// over all C(6, n) choices, a measure independent of the units of the columns (m vs rad).
// Refuses (kSingular) when even the best J_d is numerically singular.
Status choose_split(const MatN6<double>& J, CoordinateSplit& split);

namespace detail {
// free_motion_basis at the robot's N: every matrix of fixed size (a fraction of the fixed-capacity
// dynamic route's cost: the generator's projection calls it in every stage of an arrival and a hold).
template <int N, class S>
Status free_motion_basis_n(const PoseKinematics<S>& kin, const CoordinateSplit& split, Mat6F<S>& J_perp,
                           Mat6F<S>& Xi_perp) {
  constexpr int L = 6 - N;
  const Eigen::Matrix<S, N, 6> J = kin.J.template topRows<N>();
  Eigen::Matrix<S, N, N> Jd;
  Eigen::Matrix<S, N, L> Jf;
  for (int k = 0; k < N; ++k) Jd.col(k) = J.col(split.dependent_at(k));
  for (int j = 0; j < L; ++j) Jf.col(j) = J.col(split.free_at(j));
  Eigen::Matrix<S, N, L> X;
  if (!solve_fixed_impl<N>(Jd, Jf, X)) return Status::kSingular;  // J_d⁻¹ J_f; rank(D_d) < n or a kinematic singularity
  Eigen::Matrix<S, 6, L> jp = Eigen::Matrix<S, 6, L>::Zero();
  for (int k = 0; k < N; ++k) jp.row(split.dependent_at(k)) = -X.row(k);
  for (int j = 0; j < L; ++j) jp(split.free_at(j), j) = S(1);
  J_perp = jp;
  Xi_perp.resize(6, L);
  Xi_perp.template topRows<3>() = jp.template topRows<3>();
  Xi_perp.template bottomRows<3>() = kin.H * jp.template bottomRows<3>();
  return Status::kOk;
}
}  // namespace detail

// J⊥ = Pᵀ [−J_d⁻¹ J_f; I] (eq. 21-22) and Ξ⊥ = D J⊥ (eq. 23).
template <class S>
Status free_motion_basis(const PoseKinematics<S>& kin, const CoordinateSplit& split, Mat6F<S>& J_perp,
                         Mat6F<S>& Xi_perp) {
  const int n = kin.n;
  if (n == 0 || split.n != n) return Status::kInvalidArgument;
  return at_cable_count(
      n, [&](auto N) { return detail::free_motion_basis_n<decltype(N)::value>(kin, split, J_perp, Xi_perp); });
}

}  // namespace cdpr
