// What each natural mode does to the cable tensions, which the drives measure as their torque: the
// model's side of pairing measured modes with modelled ones by their shapes (MAC) instead of by the
// order of their frequencies, which crosses between poses and between model and robot.
//
// In mode j the platform moves along the free twists, δt = Ξ⊥ γ_j e^{iωt}, at fixed cable lengths
// (the drives hold them). The linearised balance of the platform under the net wrench f − Ξᵀτ,
// M δṫ = −(K + Q) δt − Ξᵀ δτ (eq. 25, 37-39), gives the tension change that keeps the lengths:
// Ξᵀ δτ = (ω² M − K − Q) Ξ⊥ γ. Its projection
// on the free twists is the modal equation itself (eq. 52, with M⊥₀ and K⊥₀ of eq. 50-51), so the right
// side lies in the range of Ξᵀ and δτ is exact.
#pragma once

#include <Eigen/Core>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/status.hpp"

namespace cdpr::host {

// n × λ: column j the tension change (N) of mode j (the analysis's order, ascending frequency) per unit
// modal coordinate (γᵀ M⊥₀ γ = 1). kOk, or the kinematics' status at the analysis's pose.
Status mode_tension_shapes(const Robot& robot, const EquilibriumAnalysis& eq, Eigen::MatrixXd& shapes);

}  // namespace cdpr::host
