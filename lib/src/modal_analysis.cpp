#include "cdpr/dynamics/modal_analysis.hpp"

#include <cmath>
#include <complex>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace cdpr {
namespace {

constexpr double kTwoPi = 2.0 * kPi;
constexpr double kSymmetryTolerance = 1e-10;   // relative, decides the symmetric route
constexpr double kRealTolerance = 1e-9;        // relative imaginary part still called real

}  // namespace

Status modal_analysis(const MatFF<double>& M_perp, const MatFF<double>& K_perp, ModalAnalysis& out) {
  const int lambda = static_cast<int>(M_perp.rows());
  out.lambda = 0;
  if (lambda < 1 || lambda > kMaxFree || M_perp.cols() != lambda || K_perp.rows() != lambda ||
      K_perp.cols() != lambda)
    return Status::kInvalidArgument;
  if (!M_perp.allFinite() || !K_perp.allFinite()) return Status::kNotFinite;

  // M⊥₀ = L Lᵀ turns the generalised problem into a standard one, A = L⁻¹ K⊥₀ L⁻ᵀ, similar to
  // M⊥₀⁻¹ K⊥₀; its eigenvectors v give γ = L⁻ᵀ v, already M-normalised when ‖v‖ = 1.
  const Eigen::LLT<MatFF<double>> llt(M_perp);
  if (llt.info() != Eigen::Success) return Status::kSingular;
  MatFF<double> A = llt.matrixL().solve(K_perp);
  A = llt.matrixL().solve(A.transpose()).transpose();

  const double scale = K_perp.cwiseAbs().maxCoeff();
  const bool symmetric = (K_perp - K_perp.transpose()).cwiseAbs().maxCoeff() <= kSymmetryTolerance * scale;

  VecF<double> values(lambda);
  MatFF<double> vectors(lambda, lambda);
  double max_imag = 0.0;
  if (symmetric) {
    const MatFF<double> As = 0.5 * (A + A.transpose());
    const Eigen::SelfAdjointEigenSolver<MatFF<double>> eig(As);
    if (eig.info() != Eigen::Success) return Status::kEigenFailure;
    values = eig.eigenvalues();
    vectors = eig.eigenvectors();
  } else {
    const Eigen::EigenSolver<MatFF<double>> eig(A);
    if (eig.info() != Eigen::Success) return Status::kEigenFailure;
    // Sort by real part (insertion sort over at most 4 entries).
    int idx[kMaxFree];
    for (int j = 0; j < lambda; ++j) idx[j] = j;
    for (int j = 1; j < lambda; ++j) {
      for (int k = j; k > 0 && eig.eigenvalues()[idx[k]].real() < eig.eigenvalues()[idx[k - 1]].real(); --k) {
        const int tmp = idx[k]; idx[k] = idx[k - 1]; idx[k - 1] = tmp;
      }
    }
    for (int j = 0; j < lambda; ++j) {
      const std::complex<double> ev = eig.eigenvalues()[idx[j]];
      values[j] = ev.real();
      max_imag = std::fmax(max_imag, std::abs(ev.imag()) / std::fmax(std::abs(ev), 1e-300));
      // A real eigenvalue has a real eigenvector up to a complex phase: rotate the largest
      // component onto the real axis and keep the real part.
      Eigen::Matrix<std::complex<double>, Eigen::Dynamic, 1, 0, kMaxFree, 1> v = eig.eigenvectors().col(idx[j]);
      Eigen::Index big = 0;
      v.cwiseAbs().maxCoeff(&big);
      const std::complex<double> phase = std::conj(v[big]) / std::abs(v[big]);
      vectors.col(j) = (v * phase).real();
      vectors.col(j).normalize();
    }
  }

  out.omega_squared = values;
  out.frequencies_hz.resize(lambda);
  out.modes = llt.matrixU().solve(vectors);  // γ = L⁻ᵀ v
  bool stable = max_imag <= kRealTolerance;
  for (int j = 0; j < lambda; ++j) {
    const double w2 = values[j];
    stable = stable && w2 > 0.0;
    out.frequencies_hz[j] = w2 > 0.0 ? std::sqrt(w2) / kTwoPi : 0.0;
    const double g = std::sqrt(out.modes.col(j).dot(M_perp * out.modes.col(j)));
    out.modes.col(j) /= g;
  }
  out.stable = stable;
  out.symmetric = symmetric;
  out.max_relative_imaginary = max_imag;
  out.lambda = lambda;
  return Status::kOk;
}

}  // namespace cdpr
