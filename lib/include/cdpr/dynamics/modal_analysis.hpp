// Natural oscillations about an equilibrium (eq. 52-55): (Λ² M⊥₀ + K⊥₀) γ = 0.
// With ω² = −Λ², the equilibrium is stable iff every ω² is real and positive (eq. 54), and then
// f_j = ω_j / 2π (eq. 55). Mode shapes are normalised so that γᵀ M⊥₀ γ = 1.
// Double only: Eigen's eigensolvers do not take ceres::Jet (identification uses the eigenvalue
// sensitivity dλ = γᵀ(∂K − λ ∂M)γ instead).
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

struct ModalAnalysis {
  int lambda = 0;
  VecF<double> omega_squared;   // −Λ², ascending (real parts)
  VecF<double> frequencies_hz;  // ascending; 0 for a mode that is not oscillatory
  MatFF<double> modes;          // columns γ_j, γᵀM⊥₀γ = 1, in the order of the frequencies
  bool stable = false;
  bool symmetric = false;               // K⊥₀ symmetric (μ = 0): solved as a symmetric-definite problem
  double max_relative_imaginary = 0.0;  // |Im ω²| / |ω²|, 0 in the symmetric case
};

// Fails with kSingular if M⊥₀ is not positive definite and kEigenFailure if the (bounded) QR
// iterations do not converge; an unstable equilibrium is kOk with stable = false.
Status modal_analysis(const MatFF<double>& M_perp, const MatFF<double>& K_perp, ModalAnalysis& out);

}  // namespace cdpr
