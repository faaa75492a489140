// The external wrench f about P (eq. 25) and the load part Q of the stiffness (eq. 39).
// Two forces act: gravity m g at G (P→G = s′) and the optional force φ at Q (P→Q = q′), plus the
// moment μ; f = [m g + φ; s′ × m g + q′ × φ + μ].
// Both forces and μ are fixed in the world frame and both points fixed in the platform, so
// ∂φ/∂ζ = ∂μ/∂ζ = ∂ᴾq′/∂ζ = 0 and F of eq. (39) vanishes.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/model/skew.hpp"

namespace cdpr {

template <class S>
Vec6<S> external_wrench(const RobotT<S>& robot, const Mat3<S>& R) {
  const Vec3<S> weight = robot.mass * robot.gravity;
  const Vec3<S> s = R * robot.com;
  const Vec3<S> q = R * robot.wrench.point;
  Vec6<S> f;
  f.template head<3>() = weight + robot.wrench.force;
  f.template tail<3>() = s.cross(weight) + q.cross(robot.wrench.force) + robot.wrench.moment;
  return f;
}

// The lower-right block of Q in eq. (39): −Σ φ̃_k q̃′_k over the applied forces, so that
// −∂f/∂ζ = Q D. (The printed eq. (41) shows this term with the opposite sign; finite
// differences agree with eq. (39).)
template <class S>
Mat3<S> load_stiffness_block(const RobotT<S>& robot, const Mat3<S>& R) {
  const Vec3<S> weight = robot.mass * robot.gravity;
  return -(skew(weight) * skew(Vec3<S>(R * robot.com)) +
           skew(robot.wrench.force) * skew(Vec3<S>(R * robot.wrench.point)));
}

}  // namespace cdpr
