// Whether the internal dynamics of eq. (68) can be integrated: they are the zero dynamics of the
// controlled coordinates. With ζ_d held at an equilibrium, ζ̈_f = M_f⁻¹ Ξ⊥ᵀ f(ζ_f) (eq. 68 with
// ζ̇ = 0, ζ̈_d = 0), and Ξ⊥ᵀ f = 0 there, so the linearisation is δζ̈_f = A δζ_f with
//   A = M_f⁻¹ ∂(Ξ⊥ᵀ f)/∂ζ_f   (s⁻²; ζ_d held, so the cable lengths change with ζ_f).
// The free coordinates only oscillate about the path when every eigenvalue of A is real and
// negative; an eigenvalue a > 0 is a solution growing like e^{√a t}, a complex one grows too. This
// is a property of the point whose motion is prescribed (P, the platform frame's origin), not of
// the equilibrium: with the cable lengths held the same pose can be stable (K⊥, eq. 54) while
// prescribing P's motion is not — the plant driven by those lengths is fine, the planner's
// integration is not. Moving the controlled point (kinematics/platform_origin.hpp) changes A.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

// A growth slower than this (1/s) counts as stable: over a move of a few seconds it stays within a
// few times the swing the law excites, and the generator's run-away check catches anything beyond.
// (The paper's 3- and 2-cable robots have complex pairs growing at 0.3-0.5 /s and always planned
// fine; the camera rig with P prescribed grows at 38 /s.)
inline constexpr double kGrowthTolerance = 1.0;

struct ZeroDynamics {
  int lambda = 0;
  double real[kMaxFree] = {};  // eigenvalues of A (s⁻²), ascending by real part
  double imaginary[kMaxFree] = {};
  double growth_rate = 0.0;  // 1/s: the fastest growth max Re √a over the eigenvalues (0: all real, ≤ 0)
  double fastest = 0.0;      // rad/s: max |a|^½, the stiffest rate the integration must resolve
  bool stable = false;       // growth_rate ≤ kGrowthTolerance
};

// A at `pose` (an equilibrium with the controlled coordinates of `controlled` held), by central
// differences of eq. (68)'s acceleration over each free coordinate. kSingular when M_f is singular
// there (the prescribed motion does not determine the free one).
Status zero_dynamics_at_rest(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& pose,
                             ZeroDynamics& out);

}  // namespace cdpr
