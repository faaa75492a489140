#include "cdpr/dynamics/modal_analysis.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "cdpr/solver/real_eigenvalues.hpp"

namespace cdpr {
namespace {

constexpr double kTwoPi = 2.0 * kPi;
constexpr double kSymmetryTolerance = 1e-10;  // relative, decides the symmetric route
constexpr double kRealTolerance = 1e-9;       // relative imaginary part still called real

// Only heap-free Eigen paths (see solver/dense_solve.hpp): the two-sided Jacobi SVD of square
// matrices, and solver/real_eigenvalues.hpp for a non-symmetric K⊥.
using Svd = Eigen::JacobiSVD<MatFF<double>, Eigen::NoQRPreconditioner>;

// Insertion sort of the first `n` indices by `key` (n ≤ 4).
void sort_indices(const double* key, int n, int* idx) {
  for (int j = 0; j < n; ++j) idx[j] = j;
  for (int j = 1; j < n; ++j) {
    for (int k = j; k > 0 && key[idx[k]] < key[idx[k - 1]]; --k) {
      const int t = idx[k];
      idx[k] = idx[k - 1];
      idx[k - 1] = t;
    }
  }
}

}  // namespace

Status modal_analysis(const MatFF<double>& M_perp, const MatFF<double>& K_perp, ModalAnalysis& out) {
  const int lambda = static_cast<int>(M_perp.rows());
  out.lambda = 0;
  if (lambda < 1 || lambda > kMaxFree || M_perp.cols() != lambda || K_perp.rows() != lambda || K_perp.cols() != lambda)
    return Status::kInvalidArgument;
  if (!M_perp.allFinite() || !K_perp.allFinite()) return Status::kNotFinite;

  // M⊥₀ = U Σ Uᵀ. With W = U Σ^(-1/2) the generalised problem K γ = ω² M γ becomes the standard
  // A v = ω² v with A = Wᵀ K W (similar to M⁻¹K) and γ = W v, M-normalised when ‖v‖ = 1.
  const Svd mass(M_perp, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VecF<double>& sigma = mass.singularValues();
  if (!(sigma[lambda - 1] > 1e-12 * sigma[0])) return Status::kSingular;
  for (int j = 0; j < lambda; ++j) {
    // A symmetric matrix has U = V column by column iff it is positive definite.
    if (mass.matrixU().col(j).dot(mass.matrixV().col(j)) < 0.5) return Status::kSingular;
  }
  MatFF<double> W = mass.matrixU();
  for (int j = 0; j < lambda; ++j) W.col(j) /= std::sqrt(sigma[j]);
  const MatFF<double> A = W.transpose() * K_perp * W;

  const double scale = K_perp.cwiseAbs().maxCoeff();
  const bool symmetric = (K_perp - K_perp.transpose()).cwiseAbs().maxCoeff() <= kSymmetryTolerance * scale;

  double values[kMaxFree];
  double imaginary[kMaxFree] = {0.0, 0.0, 0.0, 0.0};
  MatFF<double> vectors(lambda, lambda);
  if (symmetric) {
    // Shift by c ≥ spectral radius: B = A + cI is positive semi-definite, so its SVD is its eigen
    // decomposition (U = V), and ω² = σ − c.
    const MatFF<double> As = 0.5 * (A + A.transpose());
    const double c = As.cwiseAbs().colwise().sum().maxCoeff();
    const MatFF<double> B = As + c * MatFF<double>::Identity(lambda, lambda);
    const Svd eig(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
    for (int j = 0; j < lambda; ++j) values[j] = eig.singularValues()[j] - c;
    vectors = eig.matrixU();
  } else {
    // The eigenvalues from the real Schur form of A (A = Q T Qᵀ).
    if (const Status st = real_eigenvalues(A, values, imaginary); st != Status::kOk) return st;
    // Each mode: the null vector of A − ω²I, the right singular vector of its smallest singular
    // value. (For a complex pair, an unstable case, it is the nearest real direction.)
    for (int j = 0; j < lambda; ++j) {
      const MatFF<double> shifted = A - values[j] * MatFF<double>::Identity(lambda, lambda);
      const Svd null(shifted, Eigen::ComputeFullU | Eigen::ComputeFullV);
      vectors.col(j) = null.matrixV().col(lambda - 1);
    }
  }

  int order[kMaxFree];
  sort_indices(values, lambda, order);
  out.omega_squared.resize(lambda);
  out.frequencies_hz.resize(lambda);
  out.modes.resize(lambda, lambda);
  double max_imag = 0.0;
  bool stable = true;
  for (int j = 0; j < lambda; ++j) {
    const int k = order[j];
    const double w2 = values[k];
    const double magnitude = std::sqrt(w2 * w2 + imaginary[k] * imaginary[k]);
    max_imag = std::fmax(max_imag, std::fabs(imaginary[k]) / std::fmax(magnitude, 1e-300));
    out.omega_squared[j] = w2;
    out.frequencies_hz[j] = w2 > 0.0 ? std::sqrt(w2) / kTwoPi : 0.0;
    stable = stable && w2 > 0.0;
    out.modes.col(j) = W * vectors.col(k);
    const double g = std::sqrt(out.modes.col(j).dot(M_perp * out.modes.col(j)));
    out.modes.col(j) /= g;
  }
  out.stable = stable && max_imag <= kRealTolerance;
  out.symmetric = symmetric;
  out.max_relative_imaginary = max_imag;
  out.lambda = lambda;
  return Status::kOk;
}

}  // namespace cdpr
