// Ξ, J (eq. 5-7), the split and the nullspaces (eq. 13-23) against finite differences, and the
// scalar templating against Eigen's forward-mode automatic differentiation.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "cdpr/kinematics/constraint_manifold.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "finite_difference.hpp"
#include "test_support.hpp"

#include <unsupported/Eigen/AutoDiff>  // after Eigen/Core

namespace cdpr {
namespace {

struct Case {
  const char* robot;
  AngleConvention angles;
};

class JacobianTest : public ::testing::TestWithParam<Case> {
 protected:
  Robot robot() const {
    Robot r = test::load_robot(GetParam().robot);
    r.angles = GetParam().angles;
    return r;
  }
  // Kinematics, the best-conditioned split and the free-motion bases at one pose.
  struct AtPose {
    PoseKinematics<double> kin;
    CoordinateSplit split;
    Mat6F<double> J_perp, Xi_perp;
  };
  static void at_pose(const Robot& r, const Vec6<double>& zeta, AtPose& a) {
    ASSERT_EQ(compute_pose_kinematics(r, zeta, a.kin), Status::kOk);
    ASSERT_EQ(choose_split(a.kin.J, a.split), Status::kOk);
    ASSERT_EQ(free_motion_basis(a.kin, a.split, a.J_perp, a.Xi_perp), Status::kOk);
  }
  // Poses inside the prototype's frame, below the pulleys.
  static std::vector<Vec6<double>> poses() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> x(0.5, 1.8), y(-0.8, 0.4), z(-0.8, -0.1), e(-0.5, 0.5);
    std::vector<Vec6<double>> out;
    for (int k = 0; k < 50; ++k) out.push_back(test::pose(x(rng), y(rng), z(rng), e(rng), e(rng), e(rng)));
    return out;
  }
};

TEST_P(JacobianTest, AnalyticJacobianIsTheGradientOfTheLengths) {
  const Robot r = robot();
  for (const Vec6<double>& zeta : poses()) {
    PoseKinematics<double> kin;
    ASSERT_EQ(compute_pose_kinematics(r, zeta, kin), Status::kOk);
    const Eigen::MatrixXd fd = test::central_difference(
        [&](const Vec6<double>& z) {
          VecN<double> l;
          EXPECT_EQ(inverse_kinematics(r, z, l), Status::kOk);
          return Eigen::VectorXd(l);
        },
        zeta);
    EXPECT_LT(test::relative_error(Eigen::MatrixXd(kin.J), fd), 1e-8);
    // J = ΞD (eq. 7)
    EXPECT_LT((kin.J - kin.Xi * twist_map(kin.H)).norm(), 1e-15);
  }
}

TEST_P(JacobianTest, NullspacesAnnihilateTheJacobians) {
  const Robot r = robot();
  for (const Vec6<double>& zeta : poses()) {
    AtPose a;
    ASSERT_NO_FATAL_FAILURE(at_pose(r, zeta, a));
    const auto& [kin, split, J_perp, Xi_perp] = a;
    EXPECT_LT((kin.J * J_perp).cwiseAbs().maxCoeff(), 1e-13);    // eq. (18)
    EXPECT_LT((kin.Xi * Xi_perp).cwiseAbs().maxCoeff(), 1e-13);  // Ξ Ξ⊥ = 0
    for (int j = 0; j < split.free_count(); ++j) {               // the free rows of J⊥ are I (eq. 21)
      for (int i = 0; i < split.free_count(); ++i) EXPECT_EQ(J_perp(split.free_at(i), j), i == j ? 1.0 : 0.0);
    }
  }
}

// J⊥ = ∂ζ/∂ζ_f on the manifold l(ζ) = l₀ (eq. 29).
TEST_P(JacobianTest, FreeMotionBasisIsTheTangentOfTheConstraintManifold) {
  const Robot r = robot();
  int checked = 0;
  for (const Vec6<double>& zeta : poses()) {
    AtPose a;
    ASSERT_NO_FATAL_FAILURE(at_pose(r, zeta, a));
    const auto& [kin, split, J_perp, Xi_perp] = a;
    const VecN<double> l0 = kin.lengths;
    Eigen::VectorXd zf(split.free_count());
    for (int j = 0; j < split.free_count(); ++j) zf[j] = zeta[split.free_at(j)];
    bool ok = true;
    const Eigen::MatrixXd fd = test::central_difference(
        [&](const Eigen::VectorXd& f) {
          Vec6<double> z = zeta;
          for (int j = 0; j < split.free_count(); ++j) z[split.free_at(j)] = f[j];
          PoseKinematics<double> k2;
          ok = ok && solve_dependent_coordinates(r, l0, split, z, k2) == Status::kOk;
          return Eigen::VectorXd(z);
        },
        zf, 1e-6);
    ASSERT_TRUE(ok);
    EXPECT_LT(test::relative_error(Eigen::MatrixXd(J_perp), fd), 1e-7);
    ++checked;
  }
  EXPECT_EQ(checked, 50);
}

INSTANTIATE_TEST_SUITE_P(
    Robots, JacobianTest,
    ::testing::Values(Case{"unibo-4cable", AngleConvention::kXyz}, Case{"unibo-3cable", AngleConvention::kXyz},
                      Case{"unibo-2cable", AngleConvention::kXyz}, Case{"unibo-4cable", AngleConvention::kZyx},
                      Case{"unibo-2cable", AngleConvention::kZyx}),
    [](const auto& info) {
      return std::string(info.param.robot).substr(6) + (info.param.angles == AngleConvention::kXyz ? "_xyz" : "_zyx");
    });

// The same templated kinematics run on Eigen's AutoDiffScalar: its derivative of l(ζ) is J.
TEST(ScalarTemplating, AutomaticDifferentiationGivesTheAnalyticJacobian) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
  const Robot robot = test::load_robot("unibo-4cable");
  const RobotT<AD> robot_ad = robot.cast<AD>();
  const Vec6<double> zeta = test::pose(1.1, -0.2, -0.3, 0.1, -0.2, 0.05);
  Vec6<AD> zeta_ad;
  for (int k = 0; k < 6; ++k) zeta_ad[k] = AD(zeta[k], 6, k);
  PoseKinematics<AD> kin_ad;
  ASSERT_EQ(compute_pose_kinematics(robot_ad, zeta_ad, kin_ad), Status::kOk);
  PoseKinematics<double> kin;
  ASSERT_EQ(compute_pose_kinematics(robot, zeta, kin), Status::kOk);
  for (int i = 0; i < robot.n; ++i) {
    EXPECT_NEAR(kin_ad.lengths[i].value(), kin.lengths[i], 1e-15);
    EXPECT_LT((kin_ad.lengths[i].derivatives().transpose() - kin.J.row(i)).norm(), 1e-13);
  }
}

TEST(CoordinateSplit, RefusesBadIndices) {
  CoordinateSplit s;
  const int repeated[4] = {0, 1, 1, 5};
  const int out_of_range[4] = {0, 1, 2, 6};
  const int ok[4] = {5, 0, 1, 2};
  EXPECT_EQ(make_split(4, repeated, s), Status::kInvalidArgument);
  EXPECT_EQ(make_split(4, out_of_range, s), Status::kInvalidArgument);
  EXPECT_EQ(make_split(6, ok, s), Status::kInvalidArgument);
  ASSERT_EQ(make_split(4, ok, s), Status::kOk);
  EXPECT_EQ(s.free_at(0), 3);
  EXPECT_EQ(s.free_at(1), 4);
}

TEST(CoordinateSplit, ChosenSplitIsAtLeastAsWellConditionedAsAnyOther) {
  const Robot robot = test::load_robot("unibo-3cable");
  PoseKinematics<double> kin;
  ASSERT_EQ(compute_pose_kinematics(robot, test::pose(1.0, -0.5, -0.4, -0.4, -0.1, 0.0), kin), Status::kOk);
  CoordinateSplit best;
  ASSERT_EQ(choose_split(kin.J, best), Status::kOk);
  auto measure = [&](const CoordinateSplit& s) {
    Eigen::MatrixXd Jd(3, 3);
    double scale = 1;
    for (int k = 0; k < 3; ++k) {
      Jd.col(k) = kin.J.col(s.dependent_at(k));
      scale *= Jd.col(k).norm();
    }
    return std::abs(Jd.determinant()) / scale;
  };
  const double chosen = measure(best);
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b)
      for (int c = b + 1; c < 6; ++c) {
        const int dep[3] = {a, b, c};
        CoordinateSplit s;
        ASSERT_EQ(make_split(3, dep, s), Status::kOk);
        EXPECT_LE(measure(s), chosen + 1e-12);
      }
}

}  // namespace
}  // namespace cdpr
