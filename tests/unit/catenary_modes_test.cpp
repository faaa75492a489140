// The platform's modes on heavy cables (dynamics/catenary_modes.hpp): the stiffness against central
// differences of the platform's balance; with nearly massless, stiff cables the lowest λ of the six
// frequencies are the paper's (eq. 52-55, dynamics/equilibrium_analysis.hpp, another formulation);
// the stadium's six.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cdpr/dynamics/catenary_modes.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

// The balance's residual (Σ cables' wrench + f) in newtons at ζ.
Vec6<double> balance(const Robot& robot, const VecN<double>& lengths, const Vec6<double>& zeta) {
  detail::CatenaryLengthsProblem<double> problem{robot, lengths, 1.0, {}};
  Vec6<double> r;
  Mat6<double> J;
  EXPECT_EQ(problem.evaluate(zeta, r, J), Status::kOk);
  return r;
}

TEST(CatenaryModes, TheStiffnessIsTheBalancesDerivative) {
  const auto f = host::load_robot_file(test::source_path("tests/data/heavy_cables/stadium-4cable.yaml"));
  ASSERT_TRUE(f);
  const Robot& robot = f->robot;
  const VecN<double> lengths = VecN<double>::Constant(4, 60.5);
  Vec6<double> zeta;
  zeta << 3.0, -2.0, 12.5, 0.02, -0.01, 0.05;  // not an equilibrium: K is −∂(balance)/∂ζ anywhere
  detail::CatenaryLengthsProblem<double> problem{robot, lengths, 1.0, {}};
  Vec6<double> r;
  Mat6<double> J;
  ASSERT_EQ(problem.evaluate(zeta, r, J), Status::kOk);
  for (int k = 0; k < 6; ++k) {
    const double h = k < 3 ? 1e-5 : 1e-7;
    Vec6<double> zp = zeta, zm = zeta;
    zp[k] += h;
    zm[k] -= h;
    const Vec6<double> fd = (balance(robot, lengths, zp) - balance(robot, lengths, zm)) / (2 * h);
    EXPECT_LT((fd - J.col(k)).norm(), 1e-5 * J.norm()) << k << "\n" << fd.transpose() << "\n" << J.col(k).transpose();
  }
}

TEST(CatenaryModes, NearlyMasslessStiffCablesGiveThePapersModes) {
  const Robot massless = test::load_robot("unibo-4cable");
  Robot robot = massless;
  for (int i = 0; i < robot.n; ++i) {
    robot.cables[i].mass_per_length = 1e-9;
    robot.cables[i].ea = 1e6;  // stiff modes near 50 Hz: they shift the soft ones by (f/50 Hz)², 1e-3
  }
  EquilibriumAnalysis paper;
  ASSERT_EQ(analyse_at_controlled(massless, test::controlled(4), test::pose(0.36, -0.82, -0.37, 0, 0, 0.12),
                                  AnalysisOptions{}, paper),
            Status::kOk);
  CatenaryEquilibrium<double> eq;
  NewtonOptions options;
  options.tolerance = 1e-9;
  const Vec6<double> guess = paper.pose - test::pose(0, 0, 1e-6, 0, 0, 0);  // cables taut (1 µm of stretch)
  ASSERT_EQ(catenary_equilibrium_from_lengths(robot, paper.lengths, guess, options, eq), Status::kOk);
  CatenaryModes modes;
  ASSERT_EQ(catenary_modes(robot, paper.lengths, eq.pose, modes), Status::kOk);
  EXPECT_TRUE(modes.stable);
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(modes.frequencies_hz[k], paper.modal.frequencies_hz[k], 3e-3 * paper.modal.frequencies_hz[k]) << k;
  EXPECT_GT(modes.frequencies_hz[2], 10 * paper.modal.frequencies_hz[1]);  // the cables' stretch
  std::printf("unibo-4cable, EA 1e6 N: %.5f %.5f Hz (paper's model %.5f %.5f), stretch modes from %.1f Hz\n",
              modes.frequencies_hz[0], modes.frequencies_hz[1], paper.modal.frequencies_hz[0],
              paper.modal.frequencies_hz[1], modes.frequencies_hz[2]);
}

TEST(CatenaryModes, TheStadiumsSix) {
  const auto f = host::load_robot_file(test::source_path("tests/data/heavy_cables/stadium-4cable.yaml"));
  ASSERT_TRUE(f);
  const Robot& robot = f->robot;
  const VecN<double> lengths = VecN<double>::Constant(4, 60.5);
  Vec6<double> guess;
  guess << 0, 0, 12.5, 0, 0, 0;
  CatenaryEquilibrium<double> eq;
  ASSERT_EQ(catenary_equilibrium_from_lengths(robot, lengths, guess, NewtonOptions{}, eq), Status::kOk);
  CatenaryModes heavy;
  ASSERT_EQ(catenary_modes(robot, lengths, eq.pose, heavy), Status::kOk);
  EXPECT_TRUE(heavy.stable);
  // The massless, rigid model at the same pose, for comparison.
  EquilibriumAnalysis paper;
  Robot rigid = robot;
  for (int i = 0; i < rigid.n; ++i) rigid.cables[i].mass_per_length = 0.0;
  for (int i = 0; i < rigid.n; ++i) rigid.cables[i].ea = 0.0;
  ASSERT_EQ(analyse_at_controlled(rigid, test::controlled(4), eq.pose, AnalysisOptions{}, paper), Status::kOk);
  std::printf("stadium at 60.5 m: platform modes on catenaries");
  for (int k = 0; k < 6; ++k) std::printf(" %.3f", heavy.frequencies_hz[k]);
  std::printf(" Hz; massless rigid model %.3f %.3f Hz\n", paper.modal.frequencies_hz[0], paper.modal.frequencies_hz[1]);
}

}  // namespace
}  // namespace cdpr
