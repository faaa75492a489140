// Free motion at fixed cable lengths (Section III-A): given l₀ and the free coordinates ζ_f, the
// dependent coordinates ζ_d that satisfy the n constraints (2), by Newton on J_d (eq. 15).
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/solver/bounded_newton.hpp"

namespace cdpr {

namespace detail {
template <class S>
struct ManifoldProblem {
  const RobotT<S>& robot;
  const VecN<S>& lengths;
  const CoordinateSplit& split;
  Vec6<S>& zeta;  // free entries fixed, dependent entries overwritten by x
  PoseKinematics<S>& kin;
  int size() const { return robot.n; }
  Status evaluate(const VecU<S>& x, VecU<S>& r, MatUU<S>& J) {
    Vec6<S> z = zeta;
    for (int k = 0; k < robot.n; ++k) z[split.dependent_at(k)] = x[k];
    const Status st = compute_pose_kinematics(robot, z, kin);
    if (st != Status::kOk) return st;
    r = kin.lengths - lengths;
    J.resize(robot.n, robot.n);
    for (int k = 0; k < robot.n; ++k) J.col(k) = kin.J.col(split.dependent_at(k));
    return Status::kOk;
  }
  void limit_step(const VecU<S>&, VecU<S>&) const {}
};
}  // namespace detail

// On entry `zeta` holds the free coordinates and a guess of the dependent ones; on kOk it holds
// the pose on the manifold l(ζ) = l₀ and `kin` its kinematics.
template <class S>
Status solve_dependent_coordinates(const RobotT<S>& robot, const VecN<S>& lengths, const CoordinateSplit& split,
                                   Vec6<S>& zeta, PoseKinematics<S>& kin, const NewtonOptions& options = {}) {
  if (split.n != robot.n || lengths.size() != robot.n) return Status::kInvalidArgument;
  if (!all_finite(lengths) || !all_finite(zeta)) return Status::kNotFinite;
  Vec6<S> z = zeta;
  VecU<S> x(robot.n);
  for (int k = 0; k < robot.n; ++k) x[k] = z[split.dependent_at(k)];
  detail::ManifoldProblem<S> problem{robot, lengths, split, z, kin};
  NewtonReport report;
  const Status st = bounded_newton<S>(problem, x, options, report);
  if (st != Status::kOk) return st;
  zeta = kin.zeta;
  return Status::kOk;
}

}  // namespace cdpr
