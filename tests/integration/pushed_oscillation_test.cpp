// The hand-push experiment on the plant (issue 43): the pushes where they were asked for, the hand's
// force moving the platform by about the asked displacement and then letting it swing about its rest,
// the plant's linearised frequencies within 2 % of the rigid model's (elastic cables, its own rest),
// bad settings refused with nothing run.
#include <cmath>

#include <gtest/gtest.h>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/estimation/pushed_oscillation.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "test_support.hpp"

namespace cdpr::host {
namespace {

struct RobotAtRest {
  Robot robot;
  EquilibriumAnalysis at;
};

RobotAtRest robot_at_rest() {
  RobotAtRest s;
  s.robot = test::load_robot("unibo-4cable");
  CoordinateSplit split;
  default_controlled_split(s.robot.n, split);
  EXPECT_EQ(analyse_at_controlled(s.robot, split, test::pose(1.2, -0.1, -0.5, 0, 0, 0), AnalysisOptions{}, s.at),
            Status::kOk);
  return s;
}

// The largest marker distance from the rest (the record's first sample) over [a, b] s.
double largest_offset(const OscillationRecord& r, double a, double b) {
  double m = 0.0;
  for (int k = 0; k < r.samples(); ++k)
    if (r.t[k] >= a && r.t[k] <= b)
      for (Eigen::Index c = 0; c + 2 < r.y.cols(); c += 3)
        m = std::max(m, (r.y.row(k).segment(c, 3) - r.y.row(0).segment(c, 3)).norm());
  return m;
}

TEST(PushedOscillation, PushesWhereAskedMoveThePlatformByAboutTheDisplacement) {
  const RobotAtRest s = robot_at_rest();
  FreeOscillationSettings f;
  f.noise = 0.0;
  PushSettings p;
  p.pushes = 2;
  p.free = 3.0;
  const Result<PushedOscillationExperiment> x = run_pushed_oscillation(s.robot, s.at.lengths, s.at.pose, f, p);
  ASSERT_TRUE(x) << x.error().message;
  const double period = p.rise + p.hold + p.release + p.free;
  ASSERT_EQ(x->contact_start.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(x->contact_start[k], p.lead + k * period, 1e-12);
    EXPECT_NEAR(x->contact_end[k] - x->contact_start[k], p.rise + p.hold + p.release, 1e-12);
  }
  EXPECT_NEAR(x->record.t.back(), p.lead + 2 * period, 0.011);
  // Before the first push the platform is at rest; the push moves it by about `displacement`.
  EXPECT_LT(largest_offset(x->record, 0.0, p.lead), 1e-4);
  const double pushed = largest_offset(x->record, p.lead, p.lead + period);
  EXPECT_GT(pushed, 0.2 * p.displacement);
  EXPECT_LT(pushed, 5.0 * p.displacement);
  EXPECT_EQ(x->slack_events, 0);
  EXPECT_GT(x->min_tension, 0.0);
  ASSERT_EQ(x->plant_hz.size(), static_cast<std::size_t>(x->model.modal.lambda));
  for (int j = 0; j < x->model.modal.lambda; ++j) {
    EXPECT_NEAR(x->plant_hz[j], x->model.modal.frequencies_hz[j], 0.02 * x->model.modal.frequencies_hz[j]) << j;
  }
}

TEST(PushedOscillation, BadSettingsAreRefused) {
  const RobotAtRest s = robot_at_rest();
  PushSettings p;
  p.pushes = 0;
  Result<PushedOscillationExperiment> x = run_pushed_oscillation(s.robot, s.at.lengths, s.at.pose, {}, p);
  ASSERT_FALSE(x);
  EXPECT_EQ(x.error().status, Status::kInvalidArgument);
  p.pushes = 2;
  p.release = 0.0;
  x = run_pushed_oscillation(s.robot, s.at.lengths, s.at.pose, {}, p);
  ASSERT_FALSE(x);
  EXPECT_EQ(x.error().status, Status::kInvalidArgument);
}

}  // namespace
}  // namespace cdpr::host
