// One experiment row through the model: the equilibrium at the row's (offset) lengths, the natural
// frequencies there, and their derivatives with respect to every parameter.
//   - The equilibrium's derivative comes from the implicit-function theorem: one Newton step of the
//     lengths problem (statics/equilibrium.hpp, the same residual as the solver's) taken in
//     ceres::Jet from the converged double solution, x = x₀ − J(x₀)⁻¹ r(x₀, p): its value is x₀ and
//     its derivative −J⁻¹ ∂r/∂p, exactly.
//   - The frequencies' derivative from the eigenvalue sensitivity dλ = ψᵀ(∂K⊥ − λ ∂M⊥)γ with
//     ψᵀM⊥γ = 1 (ψ = γ when K⊥ is symmetric, the left eigenvector otherwise), ∂K⊥, ∂M⊥ from Jets
//     through free_motion_matrices(): Eigen's eigensolvers do not take Jets, and need not.
// Jets of 16 derivatives, as many passes as the parameters need.
#pragma once

#include <Eigen/Core>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/identification/experiment_rows.hpp"
#include "cdpr/host/identification/parameters.hpp"

namespace cdpr::host {

struct RowModel {
  EquilibriumAnalysis analysis;  // the row's equilibrium and modes (double)
  Eigen::VectorXd f;             // model frequencies (Hz), ascending
  Eigen::MatrixXd df;            // λ × P: ∂f/∂p (filled by row_jacobian)
  Eigen::MatrixXd dpose;         // 6 × P
  Eigen::MatrixXd dtensions;     // n × P
};

// The robot of a row (its cables, in its order) and its lengths with the offsets added.
template <class S>
Status row_robot(const RobotT<S>& full, const S* offsets, const ExperimentRow& row, RobotT<S>& sub, VecN<S>& lengths) {
  const Status st = select_cables(full, row.cables, row.n_cables, sub);
  if (st != Status::kOk) return st;
  lengths.resize(row.n_cables);
  for (int c = 0; c < row.n_cables; ++c) lengths[c] = S(row.lengths[c]) + offsets[row.cables[c]];
  return Status::kOk;
}

// A first guess of a row's equilibrium: its `pose` when the file has one, else the hanging guess.
Vec6<double> row_initial_guess(const Robot& full, const ExperimentRow& row);

// The equilibrium and frequencies at `flat` from `guess`.
Status solve_row(const Robot& base, const ParameterLayout& layout, const double* flat, const ExperimentRow& row,
                 const Vec6<double>& guess, RowModel& out);
// ∂f, ∂pose, ∂tensions at out.analysis (solve_row first).
Status row_jacobian(const Robot& base, const ParameterLayout& layout, const double* flat, const ExperimentRow& row,
                    RowModel& out);

}  // namespace cdpr::host
