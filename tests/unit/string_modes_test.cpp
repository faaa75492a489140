// A cable's transverse modes as a taut string (dynamics/string_modes.hpp) against beads on a string:
// N equal masses μ a on a massless string of tension T, a = L/(N + 1) apart, whose transverse
// stiffness is (T/a) tridiag(−1, 2, −1); its lowest eigenfrequencies tend to the string's as 1/N².
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "cdpr/dynamics/string_modes.hpp"

namespace cdpr {
namespace {

TEST(StringModes, TheTautStringIsTheLimitOfBeadsOnAString) {
  const double L = 60.8, T = 152.2, mu = 0.05;  // the stadium's cable of issue 37
  const int N = 400;
  const double a = L / (N + 1);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N);
  for (int j = 0; j < N; ++j) {
    K(j, j) = 2 * T / a;
    if (j > 0) K(j, j - 1) = K(j - 1, j) = -T / a;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(K / (mu * a), Eigen::EigenvaluesOnly);
  for (int k = 1; k <= 3; ++k) {
    const double beads = std::sqrt(eig.eigenvalues()[k - 1]) / (2 * M_PI);
    EXPECT_NEAR(taut_string_frequency(k, L, T, mu), beads, 1e-5 * k * k * beads) << k;  // (kπ/2N)²/6
  }
  EXPECT_NEAR(taut_string_frequency(1, L, T, mu), 0.4537, 1e-4);  // issue 37's 0.45 Hz
  EXPECT_NEAR(taut_string_frequency(3, L, T, mu), 1.361, 1e-3);
  EXPECT_EQ(taut_string_frequency(1, L, 0.0, mu), 0.0);  // a slack or massless cable has none
  EXPECT_EQ(taut_string_frequency(1, L, T, 0.0), 0.0);
}

}  // namespace
}  // namespace cdpr
