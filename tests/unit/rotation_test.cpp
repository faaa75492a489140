// R(ε), H(ε) (eq. 3) and the change of parametrisation, for both conventions.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "cdpr/model/rotation.hpp"
#include "cdpr/model/skew.hpp"
#include "finite_difference.hpp"

namespace cdpr {
namespace {

Vec3<double> vee(const Mat3<double>& w) {
  return Vec3<double>(w(2, 1), w(0, 2), w(1, 0));
}

class RotationTest : public ::testing::TestWithParam<AngleConvention> {};

TEST_P(RotationTest, IsAProperRotation) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3<double> e(angle(rng), angle(rng), angle(rng));
    const Mat3<double> R = rotation_matrix(GetParam(), e);
    EXPECT_LT((R * R.transpose() - Mat3<double>::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

// ω̃ = Ṙ Rᵀ: H ε̇ must equal the angular velocity read off the finite-difference derivative of R.
TEST_P(RotationTest, AngularVelocityMapMatchesFiniteDifferences) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> angle(-1.4, 1.4);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3<double> e(angle(rng), angle(rng), angle(rng));
    const Vec3<double> rate(angle(rng), angle(rng), angle(rng));
    const double h = 1e-6;
    const Mat3<double> dR = (rotation_matrix(GetParam(), Vec3<double>(e + h * rate)) -
                             rotation_matrix(GetParam(), Vec3<double>(e - h * rate))) /
                            (2 * h);
    const Vec3<double> omega = vee(dR * rotation_matrix(GetParam(), e).transpose());
    EXPECT_LT((angular_velocity_map(GetParam(), e) * rate - omega).norm(), 1e-8);
  }
}

TEST_P(RotationTest, AnglesFromRotationRoundTrip) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  std::uniform_real_distribution<double> wide(-3.1, 3.1);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3<double> e(wide(rng), angle(rng), wide(rng));
    const Vec3<double> back = angles_from_rotation(GetParam(), rotation_matrix(GetParam(), e));
    EXPECT_LT((back - e).norm(), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(BothConventions, RotationTest,
                         ::testing::Values(AngleConvention::kXyz, AngleConvention::kZyx));

TEST(Rotation, XyzIsRxRyRzAboutMovingAxes) {
  const Vec3<double> e(0.3, -0.2, 0.7);
  const Mat3<double> expected =
      (Eigen::AngleAxisd(e[0], Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(e[1], Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  EXPECT_LT((rotation_matrix(AngleConvention::kXyz, e) - expected).norm(), 1e-15);
  const Mat3<double> zyx =
      (Eigen::AngleAxisd(e[0], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(e[1], Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  EXPECT_LT((rotation_matrix(AngleConvention::kZyx, e) - zyx).norm(), 1e-15);
}

TEST(Rotation, SkewIsTheCrossProduct) {
  const Vec3<double> a(0.1, -2.0, 3.0), b(4.0, 0.5, -0.25);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {
TEST_P(RotationTest, RateOfTheAngularVelocityMapMatchesFiniteDifferences) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(-1.4, 1.4);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3<double> e(angle(rng), angle(rng), angle(rng));
    const Vec3<double> rate(angle(rng), angle(rng), angle(rng));
    const double h = 1e-6;
    const Mat3<double> fd = (angular_velocity_map(GetParam(), Vec3<double>(e + h * rate)) -
                             angular_velocity_map(GetParam(), Vec3<double>(e - h * rate))) /
                            (2 * h);
    EXPECT_LT((angular_velocity_map_rate(GetParam(), e, rate) - fd).norm(), 1e-8);
  }
}

// The atan2 of the angles' extraction against the library's, in every quadrant, on the axes, at
// signed zeros, at magnitudes far apart and at the values that are not finite.
bool within_two_ulp(double got, double want) {
  if (std::isnan(want)) return std::isnan(got);
  if (got == want) return std::signbit(got) == std::signbit(want);  // ±0 and ±π keep their sign
  const double ulp = std::nextafter(std::fabs(want), std::numeric_limits<double>::infinity()) - std::fabs(want);
  return std::fabs(got - want) <= 2.0 * ulp;
}

TEST(Rotation, AngleAtan2IsTheLibrarysWithinTwoUlp) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), exponent(-30.0, 30.0);
  for (int k = 0; k < 200000; ++k) {
    const double y = unit(rng) * std::pow(10.0, k % 2 ? exponent(rng) : 0.0);
    const double x = unit(rng) * std::pow(10.0, k % 3 ? 0.0 : exponent(rng));
    ASSERT_TRUE(within_two_ulp(angle_atan2(y, x), std::atan2(y, x)))
        << "y " << y << " x " << x << ": " << angle_atan2(y, x) << " against " << std::atan2(y, x);
  }
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double specials[] = {0.0, -0.0, 1.0, -1.0, 1e-310, -1e-310, 1e300, -1e300, inf, -inf, nan};
  for (double y : specials)
    for (double x : specials)
      EXPECT_TRUE(within_two_ulp(angle_atan2(y, x), std::atan2(y, x)))
          << "y " << y << " x " << x << ": " << angle_atan2(y, x) << " against " << std::atan2(y, x);
}

}  // namespace
}  // namespace cdpr
