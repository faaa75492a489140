// The linearised free motion about an equilibrium (Sections III-IV):
//   M⊥₀ = Ξ⊥ᵀ M Ξ⊥                      eq. (50)
//   K⊥₀ = Ξ⊥ᵀ [(K + Q) D − F] J⊥ = Ξ⊥ᵀ (K + Q) Ξ⊥   eq. (51), with F = 0 (see external_wrench.hpp)
// K⊥₀ is symmetric when μ = 0 (eq. 44-45) and not otherwise.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/statics/geometric_stiffness.hpp"
#include "cdpr/dynamics/mass_matrix.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"

namespace cdpr {

template <class S>
struct FreeMotion {
  int lambda = 0;         // number of free coordinates, 0 until computed
  CoordinateSplit split;  // P
  Mat6F<S> J_perp;        // ∂ζ/∂ζ_f, eq. (22, 29)
  Mat6F<S> Xi_perp;       // free twists, eq. (23)
  MatFF<S> M_perp;        // eq. (50)
  MatFF<S> K_perp;        // eq. (51)
};

template <class S>
Status free_motion_matrices(const RobotT<S>& robot, const PoseKinematics<S>& kin, const VecN<S>& tensions,
                            const CoordinateSplit& split, FreeMotion<S>& out) {
  out.lambda = 0;
  const Status st = free_motion_basis(kin, split, out.J_perp, out.Xi_perp);
  if (st != Status::kOk) return st;
  const Mat6<S> M = mass_matrix(robot, kin.R);
  const Mat6<S> KQ = stiffness_with_load(robot, kin, tensions);
  out.M_perp = out.Xi_perp.transpose() * M * out.Xi_perp;
  out.K_perp = out.Xi_perp.transpose() * KQ * out.Xi_perp;
  out.split = split;
  out.lambda = 6 - kin.n;
  return Status::kOk;
}

}  // namespace cdpr
