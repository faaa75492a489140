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

// K + Q (eq. 37 + 39): −∂(f − Ξᵀτ)/∂ζ = (K + Q) D.
template <class S>
Mat6<S> stiffness_with_load(const RobotT<S>& robot, const PoseKinematics<S>& kin, const VecN<S>& tensions) {
  Mat6<S> KQ = geometric_stiffness(kin, tensions);
  KQ.template bottomRightCorner<3, 3>() += load_stiffness_block(robot, kin.R);
  return KQ;
}

}  // namespace cdpr
