// The small dense solves of the model, restricted to the Eigen paths that reference no heap on a
// bare-metal target: FullPivLU with vector right-hand sides. (With fixed-capacity dynamic matrices,
// PartialPivLU, LLT, the QR decompositions and matrix right-hand sides go through Eigen's blocked
// kernels, whose never-taken large-size branch still calls malloc; targets/baremetal/check.sh proves
// which paths are clean.)
#pragma once

#include <Eigen/LU>

#include "cdpr/capacity.hpp"

namespace cdpr {

// Relative pivot threshold below which a matrix counts as singular.
inline constexpr double kSingularThreshold = 1e-12;

template <class Matrix>
Eigen::FullPivLU<Matrix> rank_revealing_lu(const Matrix& a) {
  Eigen::FullPivLU<Matrix> lu(a);
  lu.setThreshold(kSingularThreshold);
  return lu;
}

// X = A⁻¹ B, one column at a time.
template <class Lu, class B, class X>
void solve_columns(const Lu& lu, const B& b, X& x) {
  using Column = Eigen::Matrix<typename B::Scalar, B::RowsAtCompileTime, 1, 0, B::MaxRowsAtCompileTime, 1>;
  x.resize(lu.cols(), b.cols());
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    const Column bj = b.col(j);
    const Column xj = lu.solve(bj);
    x.col(j) = xj;
  }
}

namespace detail {
template <int N, class MatA, class MatB, class MatX>
bool solve_fixed_impl(const MatA& a, const MatB& b, MatX& x) {
  using std::abs;
  using S = typename MatA::Scalar;
  using Square = Eigen::Matrix<S, N, N>;
  using Column = Eigen::Matrix<S, N, 1>;
  const Square fixed = a;
  // Scale-free rank test: the Hadamard ratio |det A| / Π‖a_k‖ is 1 for orthogonal columns and 0 for
  // dependent ones, whatever the units of the columns.
  S scale(1);
  for (int k = 0; k < N; ++k) scale *= fixed.col(k).norm();
  if constexpr (N <= 4) {
    // Eigen's closed-form inverse (cofactors) for N ≤ 4: no pivoting loop at all.
    Square inverse = Square::Zero();
    S det(0);
    bool invertible = false;
    fixed.computeInverseAndDetWithCheck(inverse, det, invertible, S(0));
    if (!(abs(det) > S(kSingularThreshold) * scale)) return false;
    x.resize(N, b.cols());
    for (Eigen::Index j = 0; j < b.cols(); ++j) {
      const Column bj = b.col(j);
      const Column xj = inverse * bj;
      x.col(j) = xj;
    }
  } else {
    // Eigen's partial-pivot LU on the fixed-size copy (5 × 5, 6 × 6: the full balance of the
    // internal dynamics, eq. 65-68 with the tensions, in every evaluation of the cycle): a
    // fraction of FullPivLU's full pivot search, heap-free at a fixed size. det A (the product of
    // the pivots) for the same scale-free rank test; a singular A is refused before the solve.
    const Eigen::PartialPivLU<Square> lu(fixed);
    if (!(abs(lu.determinant()) > S(kSingularThreshold) * scale)) return false;
    x.resize(N, b.cols());
    for (Eigen::Index j = 0; j < b.cols(); ++j) {
      const Column bj = b.col(j);
      const Column xj = lu.solve(bj);
      x.col(j) = xj;
    }
  }
  return true;
}

// The size-N route, compiled only where the matrices can hold N rows (solve_small's dispatch names
// every size; a 4-capacity M_f never takes the 5 × 5 one).
template <int N, class MatA, class MatB, class MatX>
bool solve_fixed(const MatA& a, const MatB& b, MatX& x) {
  constexpr bool fits = (MatA::MaxRowsAtCompileTime == Eigen::Dynamic || MatA::MaxRowsAtCompileTime >= N) &&
                        (MatX::MaxRowsAtCompileTime == Eigen::Dynamic || MatX::MaxRowsAtCompileTime >= N);
  if constexpr (fits) {
    return solve_fixed_impl<N>(a, b, x);
  } else {
    return false;
  }
}
}  // namespace detail

// X = A⁻¹ B for the small square systems of the control cycle (J_d, M_f, ΞΞᵀ: 1 ≤ size ≤ 6), or
// false when A is numerically singular. The run-time size selects a fixed-size route (Eigen's
// closed-form inverse up to 4 × 4, its partial-pivot LU above), several times cheaper than the fixed-capacity
// dynamic FullPivLU and just as heap-free.
template <class MatA, class MatB, class MatX>
bool solve_small(const MatA& a, const MatB& b, MatX& x) {
  if (a.rows() != a.cols() || a.rows() != b.rows()) return false;
  switch (a.rows()) {
    case 1:
      return detail::solve_fixed<1>(a, b, x);
    case 2:
      return detail::solve_fixed<2>(a, b, x);
    case 3:
      return detail::solve_fixed<3>(a, b, x);
    case 4:
      return detail::solve_fixed<4>(a, b, x);
    case 5:
      return detail::solve_fixed<5>(a, b, x);
    case 6:
      return detail::solve_fixed<6>(a, b, x);
    default:
      return false;
  }
}

}  // namespace cdpr
