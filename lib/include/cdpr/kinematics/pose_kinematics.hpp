// Everything the model needs at one pose ζ = [p; ε]: the cables' geometry (eq. 1-2), the kinematic
// Jacobian Ξ (eq. 5-6), D(ε) (eq. 3) and the analytic Jacobian J = ΞD (eq. 7).
// PoseKinematics is a workspace (Pinocchio's "Data"): fixed size, reused from cycle to cycle.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/swivel_pulley.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/model/rotation.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

template <class S>
struct PoseKinematics {
  int n = 0;          // 0 until a successful compute
  Vec6<S> zeta;       // the pose
  AngleTrig<S> trig;  // cos, sin of ε (shared by R, H and Ḣ)
  Mat3<S> R;          // platform → world rotation
  Mat3<S> H;          // ω = H ε̇
  CableGeometry<S> cables[kMaxCables];
  VecN<S> lengths;  // l
  MatN6<S> Xi;      // Ξ: rows ξ_iᵀ = [t_iᵀ, (a′_i × t_i)ᵀ], eq. (5-6)
  MatN6<S> J;       // J = ΞD, eq. (7): the gradient of l(ζ)
};

// D(ε) = blockdiag(I, H(ε)), eq. (3).
template <class S>
Mat6<S> twist_map(const Mat3<S>& H) {
  Mat6<S> d = Mat6<S>::Zero();
  d.template topLeftCorner<3, 3>().setIdentity();
  d.template bottomRightCorner<3, 3>() = H;
  return d;
}

// `outputs` = kDirections leaves the lengths (and ψ) unset; see CableOutputs.
template <class S>
Status compute_pose_kinematics(const RobotT<S>& robot, const Vec6<S>& zeta, PoseKinematics<S>& out,
                               CableOutputs outputs = CableOutputs::kAll) {
  out.n = 0;
  if (robot.n < kMinCables || robot.n > kMaxCables) return Status::kInvalidRobot;
  if (!all_finite(zeta)) return Status::kNotFinite;
  const Vec3<S> p = zeta.template head<3>();
  const Vec3<S> eps = zeta.template tail<3>();
  out.zeta = zeta;
  out.trig = angle_trig(eps);
  out.R = rotation_matrix(robot.angles, out.trig);
  out.H = angular_velocity_map(robot.angles, out.trig);
  out.lengths.resize(outputs == CableOutputs::kAll ? robot.n : 0);
  out.Xi.resize(robot.n, 6);
  out.J.resize(robot.n, 6);
  for (int i = 0; i < robot.n; ++i) {
    const Vec3<S> a_prime = out.R * robot.cables[i].attachment;
    const Status st = swivel_pulley_kinematics(robot.cables[i], Vec3<S>(p + a_prime), a_prime, out.cables[i], outputs);
    if (st != Status::kOk) return st;
    const CableGeometry<S>& c = out.cables[i];
    if (outputs == CableOutputs::kAll) out.lengths[i] = c.length;
    const Vec3<S> moment = c.a_prime.cross(c.t);
    out.Xi.template block<1, 3>(i, 0) = c.t.transpose();
    out.Xi.template block<1, 3>(i, 3) = moment.transpose();
    out.J.template block<1, 3>(i, 0) = c.t.transpose();
    out.J.template block<1, 3>(i, 3) = moment.transpose() * out.H;
  }
  out.n = robot.n;
  return Status::kOk;
}

// Lengths only, for callers that need l(ζ) and nothing else.
template <class S>
Status inverse_kinematics(const RobotT<S>& robot, const Vec6<S>& zeta, VecN<S>& lengths) {
  PoseKinematics<S> kin;
  const Status st = compute_pose_kinematics(robot, zeta, kin);
  if (st == Status::kOk) lengths = kin.lengths;
  return st;
}

}  // namespace cdpr
