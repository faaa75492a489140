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

// M⁻¹ X in closed form, column by column: M = Aᵀ diag(m I, I_G) A with A = [I, −s̃′; 0, I], so for
// a column x = [f; n]
//   u = n − s′ × f,  M⁻¹ x = [f/m + s′ × (I_G⁻¹ u); I_G⁻¹ u]
// (I_G⁻¹ = R ᴾI_G⁻¹ Rᵀ). No factorisation of the 6 × 6 matrix: the elastic filter applies it to
// every cable's ξ_i in every period of a dry run (one ᴾI_G⁻¹ for all of them).
template <class S, int K>
Eigen::Matrix<S, 6, K> mass_matrix_solve(const RobotT<S>& robot, const Mat3<S>& R, const Eigen::Matrix<S, 6, K>& X) {
  const Vec3<S> s = R * robot.com;
  const Mat3<S> body_inverse = robot.inertia_com.inverse();  // SPD (validated): closed-form 3 × 3 inverse
  const Mat3<S> world_inverse = R * body_inverse * R.transpose();
  Eigen::Matrix<S, 6, K> Y;
  for (int k = 0; k < K; ++k) {
    const Vec3<S> f = X.col(k).template head<3>();
    const Vec3<S> u = X.col(k).template tail<3>() - s.cross(f);
    const Vec3<S> w = world_inverse * u;
    Y.col(k) << f / robot.mass + s.cross(w), w;
  }
  return Y;
}

}  // namespace cdpr
