// Cable tensions at rest from the static balance Ξᵀτ = f (eq. 24 with v = v̇ = 0), in the
// least-squares sense: six equations, n unknowns. The residual ‖Ξᵀτ − f‖ measures how far the pose
// is from a static equilibrium.
#pragma once

#include <Eigen/QR>

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/statics/external_wrench.hpp"

namespace cdpr {

template <class S>
Status rest_tensions(const RobotT<S>& robot, const PoseKinematics<S>& kin, VecN<S>& tensions, S* residual = nullptr) {
  if (kin.n == 0 || kin.n != robot.n) return Status::kInvalidArgument;
  const Vec6<S> f = external_wrench(robot, kin.R);
  const Eigen::Matrix<S, 6, Eigen::Dynamic, 0, 6, kMaxCables> XiT = kin.Xi.transpose();
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<S, 6, Eigen::Dynamic, 0, 6, kMaxCables>> qr(XiT);
  if (qr.rank() < kin.n) return Status::kSingular;
  tensions = qr.solve(f);
  if (residual) *residual = (XiT * tensions - f).norm();
  return Status::kOk;
}

}  // namespace cdpr
