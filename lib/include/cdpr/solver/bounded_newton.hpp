// A damped Newton iteration with a hard iteration cap, fixed-capacity storage and a status for
// every way it can fail. Shared by the geometrico-static problems (statics/equilibrium.hpp).
//
// A Problem provides:
//   int size() const;                                              // unknowns = equations
//   Status evaluate(const VecU<S>& x, VecU<S>& r, MatUU<S>& J);    // residual and Jacobian
//   void limit_step(const VecU<S>& x, VecU<S>& dx) const;          // e.g. cap angle steps
// and may name its own storage (`using Vector = ...; using Matrix = ...;`, fixed-size for a size
// known at compile time: the generator's projection runs in every stage of a dry run's hold).
#pragma once

#include <type_traits>

#include "cdpr/capacity.hpp"
#include "cdpr/solver/dense_solve.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

struct NewtonOptions {
  int max_iterations = 60;
  int max_backtracks = 16;
  double tolerance = 1e-11;  // on ‖r‖∞, in the problem's (scaled) units
  // One more full step from inside the tolerance (round-off instead of the tolerance). A caller
  // that starts within a step of the solution every time (the generator's projection, warm-started
  // from the last period) may skip it: one Newton step from 1e-7 m already leaves about 1e-14 m.
  bool polish = true;
};

struct NewtonReport {
  int iterations = 0;
  double residual = 0.0;  // ‖r‖∞ at exit
};

// dx = −J⁻¹ r, or false when J is numerically singular. Up to 5 unknowns (the prescribed-lengths
// projection of every stage of a dry run's arrival and hold: n ≤ 5) through solve_small's fixed-size
// routes, a fraction of the fixed-capacity FullPivLU's cost; the equilibria (6 and 6 + n unknowns)
// keep the rank-revealing LU.
template <class S>
bool newton_step(const MatUU<S>& J, const VecU<S>& r, VecU<S>& dx) {
  if (J.rows() <= 5) {
    if (!solve_small(J, r, dx)) return false;
    dx = -dx;
    return true;
  }
  const Eigen::FullPivLU<MatUU<S>> lu = rank_revealing_lu(J);
  if (!lu.isInvertible()) return false;
  dx = -lu.solve(r);
  return true;
}

// The same step at a size fixed at compile time: the route solve_small takes at that size.
template <class S, int N>
bool newton_step(const Eigen::Matrix<S, N, N>& J, const Eigen::Matrix<S, N, 1>& r, Eigen::Matrix<S, N, 1>& dx) {
  if (!detail::solve_fixed_impl<N>(J, r, dx)) return false;
  dx = -dx;
  return true;
}

namespace detail {
// The problem's storage: its own Vector and Matrix when it names them, else the fixed-capacity ones.
template <class S, class Problem, class = void>
struct NewtonStorage {
  using Vector = VecU<S>;
  using Matrix = MatUU<S>;
};
template <class S, class Problem>
struct NewtonStorage<S, Problem, std::void_t<typename Problem::Vector, typename Problem::Matrix>> {
  using Vector = typename Problem::Vector;
  using Matrix = typename Problem::Matrix;
};
}  // namespace detail

template <class S, class Problem>
Status bounded_newton(Problem& problem, typename detail::NewtonStorage<S, Problem>::Vector& x,
                      const NewtonOptions& options, NewtonReport& report) {
  using Vector = typename detail::NewtonStorage<S, Problem>::Vector;
  using Matrix = typename detail::NewtonStorage<S, Problem>::Matrix;
  const int m = problem.size();
  Vector r, r_trial, dx, x_trial;
  Matrix J, J_trial;
  r.resize(m);
  r_trial.resize(m);
  dx.resize(m);
  x_trial.resize(m);
  J.resize(m, m);
  J_trial.resize(m, m);
  Status st = problem.evaluate(x, r, J);
  if (st != Status::kOk) return st;
  bool polished = false;
  for (int it = 0; it <= options.max_iterations; ++it) {
    report.iterations = it;
    report.residual = static_cast<double>(r.template lpNorm<Eigen::Infinity>());
    if (report.residual <= options.tolerance && (polished || !options.polish)) return Status::kOk;
    if (!newton_step(J, r, dx)) return Status::kSingular;
    problem.limit_step(x, dx);
    if (report.residual <= options.tolerance) {
      // One more full step from inside the tolerance: Newton's quadratic convergence takes the
      // residual to round-off. Kept only if it does not make things worse.
      x_trial = x + dx;
      if (problem.evaluate(x_trial, r_trial, J_trial) == Status::kOk &&
          r_trial.template lpNorm<Eigen::Infinity>() <= r.template lpNorm<Eigen::Infinity>()) {
        x = x_trial;  // the problem's workspace is already at it
        r = r_trial;
        J = J_trial;
        report.residual = static_cast<double>(r.template lpNorm<Eigen::Infinity>());
      } else {
        problem.evaluate(x, r, J);  // leave the problem's workspace at the accepted x
      }
      return Status::kOk;
    }
    S alpha(1);
    bool accepted = false;
    const S norm = r.norm();
    for (int b = 0; b < options.max_backtracks; ++b) {
      x_trial = x + alpha * dx;
      if (problem.evaluate(x_trial, r_trial, J_trial) == Status::kOk &&
          r_trial.norm() < (S(1) - S(1e-4) * alpha) * norm) {
        accepted = true;
        break;
      }
      alpha *= S(0.5);
    }
    if (!accepted) {
      problem.evaluate(x, r, J);
      return Status::kNoConvergence;
    }
    x = x_trial;
    r = r_trial;
    J = J_trial;
    polished = false;
  }
  return Status::kNoConvergence;
}

}  // namespace cdpr
