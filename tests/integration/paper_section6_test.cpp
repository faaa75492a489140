// The paper's Section VI: the 4-cable robot with p and ε3 controlled, from ζs to ζe.
// Printed: the equilibrium angles of ζs and ζe (two decimals) and the frequency range along the
// straight path, [1.19, 2.21] Hz (Fig. 6). The robot file holds the rounded Tables 1-2 (r = 25 mm,
// the calibrated radii are 22.5 mm), so agreement is to the tables' rounding, not better.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/motion/path_frequencies.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

const Vec6<double> kStart = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kEnd = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);

CoordinateSplit p_and_eps3() {
  const int controlled[4] = {0, 1, 2, 5};
  CoordinateSplit s;
  EXPECT_EQ(make_split(4, controlled, s), Status::kOk);
  return s;
}

TEST(PaperSection6, EquilibriumAnglesAtStartAndEnd) {
  const Robot robot = test::load_robot("unibo-4cable");
  for (const Vec6<double>& printed : {kStart, kEnd}) {
    Vec6<double> guess = printed;
    guess[3] = 0.0;  // the free angles start from zero, not from the printed answer
    guess[4] = 0.0;
    EquilibriumAnalysis a;
    ASSERT_EQ(analyse_at_controlled(robot, p_and_eps3(), guess, AnalysisOptions{}, a), Status::kOk);
    EXPECT_TRUE(a.modal.stable);
    std::printf("printed eps1 %.2f eps2 %.2f, computed %.4f %.4f (differences %+.4f %+.4f rad)\n", printed[3],
                printed[4], a.pose[3], a.pose[4], a.pose[3] - printed[3], a.pose[4] - printed[4]);
    // Two printed decimals and rounded tables: 0.02 rad covers both.
    EXPECT_NEAR(a.pose[3], printed[3], 0.02);
    EXPECT_NEAR(a.pose[4], printed[4], 0.02);
    for (int k : {0, 1, 2, 5}) EXPECT_DOUBLE_EQ(a.pose[k], printed[k]);
  }
}

void frequency_range(AngleLaw law, double& f_min, double& f_max) {
  const Robot robot = test::load_robot("unibo-4cable");
  static PathSample samples[201];
  PathFrequencies result;
  ASSERT_EQ(analyse_path(robot, p_and_eps3(), kStart, kEnd, law, 201, samples, result), Status::kOk);
  for (const PathSample& s : samples) ASSERT_TRUE(s.stable) << "s = " << s.s;
  f_min = result.f_min;
  f_max = result.f_max;
}

TEST(PaperSection6, FrequencyRangeAlongThePathWithMeanEpsilon3) {
  double f_min, f_max;
  frequency_range(AngleLaw::kHoldMean, f_min, f_max);
  std::printf("eps3 held at its mean: f in [%.4f, %.4f] Hz, printed [1.19, 2.21] (differences %+.4f %+.4f)\n", f_min,
              f_max, f_min - 1.19, f_max - 2.21);
  EXPECT_NEAR(f_min, 1.19, 0.03);
  EXPECT_NEAR(f_max, 2.21, 0.03);
}

TEST(PaperSection6, FrequencyRangeAlongThePathWithLinearEpsilon3) {
  // Not what Fig. 6 shows (the authors held eps3 at its mean); reported for comparison. The path
  // must stay stable, and its end points are exactly the equilibria at the printed ζs and ζe.
  double f_min, f_max;
  frequency_range(AngleLaw::kLinear, f_min, f_max);
  std::printf("eps3 linear: f in [%.4f, %.4f] Hz (printed, for eps3 held at its mean: [1.19, 2.21])\n", f_min, f_max);
  const Robot robot = test::load_robot("unibo-4cable");
  double end_min = 1e9, end_max = 0.0;
  for (const Vec6<double>& end : {kStart, kEnd}) {
    EquilibriumAnalysis a;
    ASSERT_EQ(analyse_at_controlled(robot, p_and_eps3(), end, AnalysisOptions{}, a), Status::kOk);
    end_min = std::min(end_min, a.modal.frequencies_hz[0]);
    end_max = std::max(end_max, a.modal.frequencies_hz[1]);
  }
  EXPECT_LE(f_min, end_min + 1e-12);
  EXPECT_GE(f_max, end_max - 1e-12);
  EXPECT_GT(f_min, 0.5);
  EXPECT_LT(f_max, 4.0);
}

}  // namespace
}  // namespace cdpr
