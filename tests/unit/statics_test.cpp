// Tensions at rest (Ξᵀτ = f) and the two geometrico-static problems.
#include <gtest/gtest.h>

#include <cmath>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/statics/cable_tensions.hpp"
#include "cdpr/statics/equilibrium.hpp"
#include "finite_difference.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct Case {
  const char* robot;
  Vec6<double> pose;  // controlled coordinates (the first n of x y z ε3 ε2) and a guess of the rest
};

class StaticsTest : public ::testing::TestWithParam<Case> {};

TEST_P(StaticsTest, ControlledThenLengthsRoundTrip) {
  const Robot robot = test::load_robot(GetParam().robot);
  Equilibrium<double> eq;
  PoseKinematics<double> kin;
  ASSERT_EQ(equilibrium_from_controlled(robot, test::controlled(robot.n), GetParam().pose, NewtonOptions{}, eq, kin),
            Status::kOk);
  // Static balance holds and tensions are positive.
  const Vec6<double> f = external_wrench(robot, kin.R);
  EXPECT_LT((kin.Xi.transpose() * eq.tensions - f).norm(), 1e-9 * f.norm());
  for (int i = 0; i < robot.n; ++i) EXPECT_GT(eq.tensions[i], 0.0);
  // The least-squares rest tensions at that pose are the same.
  VecN<double> tau;
  double residual = 1;
  ASSERT_EQ(rest_tensions(robot, kin, tau, &residual), Status::kOk);
  EXPECT_LT((tau - eq.tensions).norm(), 1e-9 * eq.tensions.norm());
  EXPECT_LT(residual, 1e-9 * f.norm());
  // From those lengths and a distant guess, the same pose comes back.
  const VecN<double> lengths = kin.lengths;
  Vec6<double> guess = eq.pose + test::pose(0.05, -0.05, 0.05, 0.1, -0.1, 0.1);
  Equilibrium<double> back;
  PoseKinematics<double> kin2;
  ASSERT_EQ(equilibrium_from_lengths(robot, lengths, guess, NewtonOptions{}, back, kin2), Status::kOk);
  EXPECT_LT((back.pose - eq.pose).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((kin2.lengths - lengths).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((back.tensions - eq.tensions).norm(), 1e-8 * eq.tensions.norm());
  EXPECT_LE(back.report.iterations, 15);
}

INSTANTIATE_TEST_SUITE_P(Prototype, StaticsTest,
                         ::testing::Values(Case{"unibo-4cable", test::pose(1.08, -0.17, -0.10, 0, 0, 0.07)},
                                           Case{"unibo-3cable", test::pose(1.07, -0.85, -0.40, 0, 0, 0)},
                                           Case{"unibo-2cable", test::pose(0.83, -0.54, -0.67, 0, 0, 0)}),
                         [](const auto& info) { return std::string(info.param.robot).substr(6); });

// ∂(Ξᵀτ − f)/∂ζ = (K + Q) D for any fixed τ (eq. 36, 38): the Newton Jacobian of the statics.
TEST(Statics, WrenchBalanceJacobianMatchesFiniteDifferences) {
  Robot robot = test::load_robot("unibo-4cable");
  robot.wrench.force = Vec3<double>(3.0, -2.0, -5.0);
  robot.wrench.point = Vec3<double>(0.1, 0.05, -0.02);
  robot.wrench.moment = Vec3<double>(0.4, -0.3, 0.2);
  VecN<double> tau(4);
  tau << 20.0, 15.0, 30.0, 25.0;  // arbitrary, not an equilibrium
  const Vec6<double> zeta = test::pose(1.2, -0.3, -0.4, 0.2, -0.1, 0.3);
  PoseKinematics<double> kin;
  ASSERT_EQ(compute_pose_kinematics(robot, zeta, kin), Status::kOk);
  const Eigen::MatrixXd analytic = stiffness_with_load(robot, kin, tau) * twist_map(kin.H);
  const Eigen::MatrixXd fd = test::central_difference(
      [&](const Vec6<double>& z) {
        PoseKinematics<double> k;
        EXPECT_EQ(compute_pose_kinematics(robot, z, k), Status::kOk);
        return Eigen::VectorXd(k.Xi.transpose() * tau - external_wrench(robot, k.R));
      },
      zeta);
  EXPECT_LT(test::relative_error(analytic, fd), 1e-7);
}

TEST(Statics, BadInputIsRefusedWithANamedStatus) {
  const Robot robot = test::load_robot("unibo-4cable");
  Equilibrium<double> eq;
  PoseKinematics<double> kin;
  VecN<double> l(4);
  l << 1.26, 1.39, 1.41, 1.26;
  const Vec6<double> guess = test::pose(1.08, -0.17, -0.10, 0, 0, 0);
  VecN<double> short_l(3);
  short_l << 1, 1, 1;
  EXPECT_EQ(equilibrium_from_lengths(robot, short_l, guess, NewtonOptions{}, eq, kin), Status::kInvalidArgument);
  VecN<double> nan_l = l;
  nan_l[2] = std::nan("");
  EXPECT_EQ(equilibrium_from_lengths(robot, nan_l, guess, NewtonOptions{}, eq, kin), Status::kNotFinite);
  VecN<double> negative = l;
  negative[0] = -1.0;
  EXPECT_EQ(equilibrium_from_lengths(robot, negative, guess, NewtonOptions{}, eq, kin), Status::kInvalidArgument);
  Vec6<double> nan_guess = guess;
  nan_guess[3] = std::nan("");
  EXPECT_EQ(equilibrium_from_lengths(robot, l, nan_guess, NewtonOptions{}, eq, kin), Status::kNotFinite);
}

// Lengths that no taut equilibrium can have: far longer than the frame allows (the platform would
// have to hang below the cables' reach with one cable slack).
TEST(Statics, UnreachableLengthsGiveANamedStatusNeverNaN) {
  const Robot robot = test::load_robot("unibo-4cable");
  VecN<double> l(4);
  l << 0.3, 3.5, 0.3, 3.5;  // two short, two very long: the long ones cannot be taut
  EquilibriumAnalysis a;
  const Status st = analyse_at_lengths(robot, l, test::pose(1.1, -0.2, -0.3, 0, 0, 0), AnalysisOptions{}, a);
  EXPECT_NE(st, Status::kOk);
  EXPECT_TRUE(st == Status::kSlackCable || st == Status::kNoConvergence || st == Status::kSingular ||
              st == Status::kAttachmentInsidePulley || st == Status::kUnstable)
      << status_name(st);
}

TEST(Statics, ControlledPoseOutsideTheStaticWorkspaceIsSlack) {
  const Robot robot = test::load_robot("unibo-4cable");
  // Far outside the pulleys' footprint: only a pushing cable could hold the platform there.
  const Status st = [&] {
    EquilibriumAnalysis a;
    return analyse_at_controlled(robot, test::controlled(4), test::pose(4.0, 3.0, -0.5, 0, 0, 0), AnalysisOptions{}, a);
  }();
  EXPECT_TRUE(st == Status::kSlackCable || st == Status::kNoConvergence) << status_name(st);
}

// Several equilibria exist for the same lengths; Newton started upside down finds the inverted
// one, which is unstable and must be reported as such, while the search from a sane guess is stable.
TEST(Statics, UnstableEquilibriumIsReportedNotHidden) {
  const Robot robot = test::load_robot("unibo-2cable");
  Equilibrium<double> eq;
  PoseKinematics<double> kin;
  ASSERT_EQ(equilibrium_from_controlled(robot, test::controlled(2), test::pose(0.83, -0.54, -0.67, 0, 0, 0),
                                        NewtonOptions{}, eq, kin),
            Status::kOk);
  const VecN<double> lengths = kin.lengths;
  EquilibriumAnalysis upright;
  ASSERT_EQ(analyse_at_lengths(robot, lengths, eq.pose, AnalysisOptions{}, upright), Status::kOk);
  EXPECT_TRUE(upright.modal.stable);
  AnalysisOptions no_search;
  no_search.search_stable = false;
  Vec6<double> inverted = eq.pose;
  inverted[3] += kPi;
  inverted[2] += 0.4;
  EquilibriumAnalysis flipped;
  const Status st = analyse_at_lengths(robot, lengths, inverted, no_search, flipped);
  EXPECT_TRUE(st == Status::kUnstable || st == Status::kSlackCable || st == Status::kNoConvergence) << status_name(st);
  if (st == Status::kUnstable) {
    EXPECT_FALSE(flipped.modal.stable);
  }
}

}  // namespace
}  // namespace cdpr
