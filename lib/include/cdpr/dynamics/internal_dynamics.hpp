// The internal dynamics of eq. (65-68): while the controlled coordinates ζ_d follow a trajectory,
// the free coordinates ζ_f obey the platform dynamics (24) projected on the free twists Ξ⊥:
//   Ξ⊥ᵀ M D ζ̈ = Ξ⊥ᵀ (f − (M Ḋ + C D) ζ̇),   with Ξ⊥ᵀ M D Pᵀ = [M_d M_f]   (eq. 65-67)
//   ζ̈_f = M_f⁻¹ (Ξ⊥ᵀ (f − (M Ḋ + C D) ζ̇) − M_d ζ̈_d)                      (eq. 68)
// C is eq. (25)'s: [0, −m ω̃ s̃′; 0, ω̃ I_P]. The cable tensions follow from the full balance
// Ξᵀτ = f − M v̇ − C v with v = Dζ̇ and v̇ = Dζ̈ + Ḋζ̇.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr {

// How the controlled coordinates move: prescribed (ζ̈_d given: a trajectory, eq. 68), or with the
// cable lengths prescribed (l̈ given; zero: held, the free motion of Section III): ζ̈_d follows from
// l̈ = Jζ̈ + J̇ζ̇, so ζ̈_d = J_d⁻¹(l̈ − J_f ζ̈_f − J̇ζ̇), with (J̇ζ̇)_i = vᵀK_i v + ξ_iᵀḊζ̇ from eq. 33-36
// per cable.
enum class ControlledMotion { kPrescribed, kLengthsPrescribed };

struct DynamicsOutput {
  VecF<double> free_acceleration;        // ζ̈_f, in the order of controlled.free_at(j)
  VecN<double> controlled_acceleration;  // ζ̈_d (as given, or from the prescribed lengths)
  VecN<double> tensions;                 // τ (only when asked)
};

// `controlled` lists the controlled coordinates as its dependent ones; `zeta`, `zeta_dot` hold the
// whole pose and rate; `prescribed` is ζ̈_d (kPrescribed) or l̈ (kLengthsPrescribed; empty: held).
// Fills `kin` at `zeta` (its lengths only when `lengths` = kAll).
Status internal_dynamics(const Robot& robot, const CoordinateSplit& controlled, ControlledMotion motion,
                         const Vec6<double>& zeta, const Vec6<double>& zeta_dot, const VecN<double>& prescribed,
                         bool with_tensions, PoseKinematics<double>& kin, DynamicsOutput& out,
                         CableOutputs lengths = CableOutputs::kAll);

// The same with `kin` already at the pose and the free-motion bases J⊥, Ξ⊥ there (for a caller that
// had to compute them anyway: the generator's projection onto the prescribed lengths).
Status internal_dynamics_at(const Robot& robot, const CoordinateSplit& controlled, ControlledMotion motion,
                            const Vec6<double>& zeta_dot, const VecN<double>& prescribed, bool with_tensions,
                            const PoseKinematics<double>& kin, const Mat6F<double>& J_perp,
                            const Mat6F<double>& Xi_perp, DynamicsOutput& out);

}  // namespace cdpr
