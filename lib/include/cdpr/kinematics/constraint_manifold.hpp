// Free motion at fixed cable lengths (Section III-A): given l₀ and the free coordinates ζ_f, the
// dependent coordinates ζ_d that satisfy the n constraints (2), by Newton on J_d (eq. 15).
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/solver/bounded_newton.hpp"
#include "cdpr/util/at_cable_count.hpp"

namespace cdpr {

namespace detail {
// At the cable count N, fixed at compile time: the iteration's vectors and J_d are fixed-size.
template <class S, int N>
struct ManifoldProblem {
  using Vector = Eigen::Matrix<S, N, 1>;
  using Matrix = Eigen::Matrix<S, N, N>;
  const RobotT<S>& robot;
  const VecN<S>& lengths;
  const CoordinateSplit& split;
  Vec6<S>& zeta;  // free entries fixed, dependent entries overwritten by x
  PoseKinematics<S>& kin;
  int size() const { return robot.n; }
  Status evaluate(const Vector& x, Vector& r, Matrix& J) {
    Vec6<S> z = zeta;
    for (int k = 0; k < robot.n; ++k) z[split.dependent_at(k)] = x[k];
    const Status st = compute_pose_kinematics(robot, z, kin);
    if (st != Status::kOk) return st;
    r = kin.lengths - lengths;
    J.resize(robot.n, robot.n);
    for (int k = 0; k < robot.n; ++k) J.col(k) = kin.J.col(split.dependent_at(k));
    return Status::kOk;
  }
  void limit_step(const Vector&, Vector&) const {}
};

template <class S, int N>
Status solve_dependent_n(const RobotT<S>& robot, const VecN<S>& lengths, const CoordinateSplit& split, Vec6<S>& zeta,
                         PoseKinematics<S>& kin, const NewtonOptions& options) {
  Vec6<S> z = zeta;
  typename ManifoldProblem<S, N>::Vector x;
  x.resize(robot.n);
  for (int k = 0; k < robot.n; ++k) x[k] = z[split.dependent_at(k)];
  ManifoldProblem<S, N> problem{robot, lengths, split, z, kin};
  NewtonReport report;
  const Status st = bounded_newton<S>(problem, x, options, report);
  if (st != Status::kOk) return st;
  zeta = kin.zeta;
  return Status::kOk;
}
}  // namespace detail

// On entry `zeta` holds the free coordinates and a guess of the dependent ones; on kOk it holds
// the pose on the manifold l(ζ) = l₀ and `kin` its kinematics. The robot's N selects storage fixed
// at compile time (the same iteration and the same solves: solve_small's route at that size).
template <class S>
Status solve_dependent_coordinates(const RobotT<S>& robot, const VecN<S>& lengths, const CoordinateSplit& split,
                                   Vec6<S>& zeta, PoseKinematics<S>& kin, const NewtonOptions& options = {}) {
  if (split.n != robot.n || lengths.size() != robot.n) return Status::kInvalidArgument;
  if (!all_finite(lengths) || !all_finite(zeta)) return Status::kNotFinite;
  const Status st = at_cable_count(robot.n, [&](auto N) {
    return detail::solve_dependent_n<S, decltype(N)::value>(robot, lengths, split, zeta, kin, options);
  });
  return st == Status::kInvalidArgument && (robot.n < kMinCables || robot.n > kMaxCables) ? Status::kInvalidRobot : st;
}

}  // namespace cdpr
