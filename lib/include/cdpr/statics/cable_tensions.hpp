// Cable tensions at rest from the static balance Ξᵀτ = f (eq. 24 with v = v̇ = 0), in the
// least-squares sense: six equations, n unknowns, solved by the normal equations ΞΞᵀτ = Ξf (n ≤ 5,
// Ξ well conditioned away from singularities, which the rank test refuses). The residual ‖Ξᵀτ − f‖
// measures how far the pose is from a static equilibrium.
#pragma once

#include "cdpr/solver/dense_solve.hpp"
#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/statics/external_wrench.hpp"

namespace cdpr {

template <class S>
Status rest_tensions(const RobotT<S>& robot, const PoseKinematics<S>& kin, VecN<S>& tensions, S* residual = nullptr) {
  if (kin.n == 0 || kin.n != robot.n) return Status::kInvalidArgument;
  const Vec6<S> f = external_wrench(robot, kin.R);
  const MatNN<S> gram = kin.Xi * kin.Xi.transpose();
  const VecN<S> rhs = kin.Xi * f;
  if (!solve_small(gram, rhs, tensions)) return Status::kSingular;
  if (residual) *residual = (kin.Xi.transpose() * tensions - f).norm();
  return Status::kOk;
}

}  // namespace cdpr
