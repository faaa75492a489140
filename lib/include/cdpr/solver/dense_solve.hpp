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

}  // namespace cdpr
