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
  const Vec3<S> s = R * robot.com;
  const Mat3<S> ms = m * skew(s);
  const Mat3<S> RI = R * robot.inertia_com;
  // −m s̃′ s̃′ = m (‖s′‖² I − s′ s′ᵀ): the outer product instead of a second 3 × 3 product.
  Mat3<S> I_P = RI * R.transpose() - (m * s) * s.transpose();
  I_P.diagonal().array() += m * s.squaredNorm();
  Mat6<S> M;
  M.template topLeftCorner<3, 3>() = m * Mat3<S>::Identity();
  M.template topRightCorner<3, 3>() = -ms;
  M.template bottomLeftCorner<3, 3>() = ms;
  M.template bottomRightCorner<3, 3>() = I_P;
  return M;
}

// The inverse mass the cables see, Ξ M⁻¹ Ξᵀ (the elastic filter's A, dynamics/cable_elasticity.hpp),
// in closed form: M = Aᵀ diag(m I, I_G) A with A = [I, −s̃′; 0, I], so for rows ξ_i = [f_i, n_i] of Ξ
//   (Ξ M⁻¹ Ξᵀ)_ij = f_i · f_j / m + u_iᵀ I_G⁻¹ u_j,  u_i = n_i − s′ × f_i,
// and I_G⁻¹ = R ᴾI_G⁻¹ Rᵀ: u in the body frame (uᵀ R) meets the body inertia's inverse. No
// factorisation of the 6 × 6 matrix: the elastic filter needs it in every period of a dry run.
template <class S, int N>
Eigen::Matrix<S, N, N> cable_inverse_mass(const RobotT<S>& robot, const Mat3<S>& R, const Eigen::Matrix<S, N, 6>& Xi) {
  const Vec3<S> s = R * robot.com;
  const Mat3<S> body_inverse = robot.inertia_com.inverse();  // SPD (validated): closed-form 3 × 3 inverse
  const Eigen::Matrix<S, N, 3> F = Xi.template leftCols<3>();
  // Rows u_iᵀ = n_iᵀ + f_iᵀ s̃′ (= (n_i − s′ × f_i)ᵀ), then in the body frame.
  const Eigen::Matrix<S, N, 3> U = (Xi.template rightCols<3>() + F * skew(s)) * R;
  return F * F.transpose() / robot.mass + U * body_inverse * U.transpose();
}

}  // namespace cdpr
