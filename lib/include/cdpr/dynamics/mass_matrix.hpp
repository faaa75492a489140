// The platform mass matrix about P in the world frame (eq. 25):
//   M = [m I, −m s̃′; m s̃′, I_P],  I_P = I_G − m s̃′ s̃′,  s′ = R ᴾs′,  I_G = R ᴾI_G Rᵀ.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/model/skew.hpp"

namespace cdpr {

template <class S>
Mat6<S> mass_matrix(const RobotT<S>& robot, const Mat3<S>& R) {
  const S m = robot.mass;
  const Mat3<S> s = skew(Vec3<S>(R * robot.com));
  Mat6<S> M;
  M.template topLeftCorner<3, 3>() = m * Mat3<S>::Identity();
  M.template topRightCorner<3, 3>() = -m * s;
  M.template bottomLeftCorner<3, 3>() = m * s;
  M.template bottomRightCorner<3, 3>() = R * robot.inertia_com * R.transpose() - m * s * s;
  return M;
}

}  // namespace cdpr
