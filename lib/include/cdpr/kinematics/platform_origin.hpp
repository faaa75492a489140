// The platform frame's origin P is the point whose coordinates a pose gives, and so the point the
// controlled coordinates x y z prescribe during a move (eq. 61). The same robot can be described
// with the origin at another platform point C = P + c (c in the platform frame): attachments, the
// centre of mass and the wrench's point are then measured from C, the inertia about G is unchanged,
// and a physical pose [p; ε] of P is [p + R(ε) c; ε] of C. Static results (equilibria, tensions,
// free-motion frequencies) do not depend on the choice; the internal dynamics of eq. 68 do, because
// they are the zero dynamics of the point whose motion is prescribed.
#pragma once

#include "cdpr/model/robot.hpp"
#include "cdpr/model/rotation.hpp"

namespace cdpr {

// The robot with its platform origin moved to C = P + c.
template <class S>
RobotT<S> with_origin(const RobotT<S>& robot, const Vec3<S>& c) {
  RobotT<S> r = robot;
  for (int i = 0; i < r.n; ++i) r.cables[i].attachment -= c;
  r.com -= c;
  r.wrench.point -= c;
  return r;
}

// The pose of C for a pose of P (and back): the same orientation, positions apart by R(ε) c.
template <class S>
Vec6<S> pose_of_point(AngleConvention angles, const Vec6<S>& pose, const Vec3<S>& c) {
  Vec6<S> out = pose;
  out.template head<3>() += rotation_matrix(angles, Vec3<S>(pose.template tail<3>())) * c;
  return out;
}
// With R = R(ε) at hand (the cycle's kinematics computed it at this pose): no trigonometry.
template <class S>
Vec6<S> pose_from_point(const Mat3<S>& R, const Vec6<S>& pose_c, const Vec3<S>& c) {
  Vec6<S> out = pose_c;
  out.template head<3>() -= R * c;
  return out;
}

template <class S>
Vec6<S> pose_from_point(AngleConvention angles, const Vec6<S>& pose_c, const Vec3<S>& c) {
  return pose_from_point(rotation_matrix(angles, Vec3<S>(pose_c.template tail<3>())), pose_c, c);
}

// The pose rate of P from C's: ṗ_P = ṗ_C − ω × (R c), ω = H ε̇ (eq. 3); R and H at the pose.
template <class S>
Vec6<S> pose_rate_from_point(const Mat3<S>& R, const Mat3<S>& H, const Vec6<S>& rate_c, const Vec3<S>& c) {
  const Vec3<S> omega = H * Vec3<S>(rate_c.template tail<3>());
  Vec6<S> out = rate_c;
  out.template head<3>() -= omega.cross(Vec3<S>(R * c));
  return out;
}

template <class S>
Vec6<S> pose_rate_from_point(AngleConvention angles, const Vec6<S>& pose_c, const Vec6<S>& rate_c, const Vec3<S>& c) {
  const AngleTrig<S> trig = angle_trig(Vec3<S>(pose_c.template tail<3>()));
  return pose_rate_from_point(rotation_matrix(angles, trig), angular_velocity_map(angles, trig), rate_c, c);
}

}  // namespace cdpr
