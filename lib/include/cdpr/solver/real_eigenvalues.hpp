// The eigenvalues of a small real matrix (at most kMaxFree square) by the heap-free Eigen path: the
// Hessenberg reduction, then the real Schur form computed from it (no vectors). The 1×1 and 2×2
// diagonal blocks of T carry the eigenvalues. The one implementation for the modal analysis of a
// non-symmetric K⊥ (eq. 54) and the linearised internal dynamics (zero dynamics).
#pragma once

#include <cmath>

#include <Eigen/Eigenvalues>

#include "cdpr/capacity.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

// re[i] + i·im[i], i < A.rows(), in the order of T's blocks (a complex pair: +im first);
// kEigenFailure when the Schur iteration does not converge (Eigen's own bound).
inline Status real_eigenvalues(const MatFF<double>& A, double* re, double* im) {
  const int lambda = static_cast<int>(A.rows());
  const Eigen::HessenbergDecomposition<MatFF<double>> hessenberg(A);
  const MatFF<double> H = hessenberg.matrixH();
  const MatFF<double> identity = MatFF<double>::Identity(lambda, lambda);
  Eigen::RealSchur<MatFF<double>> schur(lambda);
  schur.computeFromHessenberg(H, identity, false);
  if (schur.info() != Eigen::Success) return Status::kEigenFailure;
  const MatFF<double>& T = schur.matrixT();
  for (int i = 0; i < lambda;) {
    if (i + 1 < lambda && T(i + 1, i) != 0.0) {
      const double mean = 0.5 * (T(i, i) + T(i + 1, i + 1));
      const double half = 0.5 * (T(i, i) - T(i + 1, i + 1));
      const double disc = half * half + T(i, i + 1) * T(i + 1, i);
      const double root = std::sqrt(std::fabs(disc));
      re[i] = disc >= 0.0 ? mean + root : mean;
      re[i + 1] = disc >= 0.0 ? mean - root : mean;
      im[i] = disc >= 0.0 ? 0.0 : root;
      im[i + 1] = disc >= 0.0 ? 0.0 : -root;
      i += 2;
    } else {
      re[i] = T(i, i);
      im[i] = 0.0;
      ++i;
    }
  }
  return Status::kOk;
}

}  // namespace cdpr
