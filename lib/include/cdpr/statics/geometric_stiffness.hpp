// The geometric stiffness K of eq. (37), built from ∂t_i/∂ζ = [T_i, −T_i ã′_i] D (eq. 34), and the
// sum K + Q with the load term of eq. (39). ∂(Ξᵀτ)/∂ζ = K D holds for any τ (eq. 36), which is
// also what the equilibrium Newton solver differentiates.
// Sign note: eq. (37) has +τ_i t̃_i ã′_i in the lower-right block; the printed eq. (41) flips it
// (and the φ̃q̃′ term). Finite differences agree with (37)/(39), which is what is implemented here.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/model/skew.hpp"
#include "cdpr/statics/external_wrench.hpp"

namespace cdpr {

// T_i of eq. (34): sinψ w wᵀ / (u·(a − d)) + n nᵀ / ‖ρ‖.
template <class S>
Mat3<S> tangent_rate_matrix(const CableGeometry<S>& c) {
  return (c.sin_psi / c.swivel_offset) * (c.w * c.w.transpose()) + (c.n * c.n.transpose()) / c.rho_norm;
}

// K of eq. (37).
template <class S>
Mat6<S> geometric_stiffness(const PoseKinematics<S>& kin, const VecN<S>& tensions) {
  Mat6<S> K = Mat6<S>::Zero();
  for (int i = 0; i < kin.n; ++i) {
    const CableGeometry<S>& c = kin.cables[i];
    const Mat3<S> T = tangent_rate_matrix(c);
    const Mat3<S> a = skew(c.a_prime);
    const Mat3<S> Ta = T * a;
    const S tau = tensions[i];
    K.template topLeftCorner<3, 3>() += tau * T;
    K.template topRightCorner<3, 3>() -= tau * Ta;
    K.template bottomLeftCorner<3, 3>() += tau * (a * T);
    K.template bottomRightCorner<3, 3>() += tau * (skew(c.t) * a - a * Ta);
  }
  return K;
}

// vᵀ K_i v for cable i at unit tension (K_i: cable i's term of eq. 37), v = [v_p; ω], without
// forming K_i: with g = v_p − a′_i × ω and T_i symmetric the four blocks collapse to
//   gᵀ T_i g + ωᵀ t̃_i ã′_i ω = (sinψ/(u·ρ*)) (w·g)² + (n·g)²/‖ρ‖ + (ω·a′)(t·ω) − ‖ω‖² (t·a′).
// It is the (J̇ζ̇)_i term of the internal dynamics at prescribed lengths (eq. 33-36), every stage of
// every held period of a dry run: a few dozen operations instead of a 6 × 6 matrix per cable.
template <class S>
S unit_stiffness_form(const CableGeometry<S>& c, const Vec6<S>& v) {
  const Vec3<S> omega = v.template tail<3>();
  const Vec3<S> g = v.template head<3>() - c.a_prime.cross(omega);
  const S wg = c.w.dot(g), ng = c.n.dot(g);
  return (c.sin_psi / c.swivel_offset) * wg * wg + ng * ng / c.rho_norm + omega.dot(c.a_prime) * c.t.dot(omega) -
         omega.squaredNorm() * c.t.dot(c.a_prime);
}

// K + Q (eq. 37 + 39): −∂(f − Ξᵀτ)/∂ζ = (K + Q) D.
template <class S>
Mat6<S> stiffness_with_load(const RobotT<S>& robot, const PoseKinematics<S>& kin, const VecN<S>& tensions) {
  Mat6<S> KQ = geometric_stiffness(kin, tensions);
  KQ.template bottomRightCorner<3, 3>() += load_stiffness_block(robot, kin.R);
  return KQ;
}

}  // namespace cdpr
