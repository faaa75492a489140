// The setpoint generator on the prototype: free oscillation at held lengths at the modal
// frequencies, the paper's Section VI comparison, refusals before motion, and a consistent stream.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "cdpr/kinematics/constraint_manifold.hpp"
#include "cdpr/motion/planner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

const Vec6<double> kStart = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kEnd = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);

MoveRequest section6(LawKind kind) {
  MoveRequest r;
  r.from = kStart;
  r.to = kEnd;
  default_controlled_split(4, r.controlled);
  r.kind = kind;
  r.T = 1.5;
  r.alpha = 0.2;
  r.frequency_angle_law = AngleLaw::kHoldMean;
  return r;
}

struct Case {
  const char* robot;
  Vec6<double> pose;
};

// Displace the platform along one mode at fixed lengths, let go, and measure the frequency of the
// modal coordinate from its zero crossings: the generator's held-length dynamics must oscillate at
// the modal analysis's frequency.
class FreeOscillation : public ::testing::TestWithParam<Case> {};

TEST_P(FreeOscillation, HeldLengthsOscillateAtTheModalFrequencies) {
  const Robot robot = test::load_robot(GetParam().robot);
  CoordinateSplit controlled;
  ASSERT_EQ(default_controlled_split(robot.n, controlled), Status::kOk);
  AnalysisOptions options;
  options.choose_free_coordinates = false;
  options.free_coordinates = controlled;  // modes in the generator's free coordinates
  EquilibriumAnalysis eq;
  ASSERT_EQ(analyse_at_controlled(robot, controlled, GetParam().pose, options, eq), Status::kOk);
  const int lambda = eq.modal.lambda;
  for (int mode = 0; mode < lambda; ++mode) {
    const VecF<double> gamma = eq.modal.modes.col(mode);
    Vec6<double> displaced = eq.pose;
    const double amplitude = 0.01 / gamma.cwiseAbs().maxCoeff();  // 0.01 rad or m at most
    for (int j = 0; j < lambda; ++j) displaced[controlled.free_at(j)] += amplitude * gamma[j];
    PoseKinematics<double> kin;
    ASSERT_EQ(solve_dependent_coordinates(robot, eq.lengths, controlled, displaced, kin), Status::kOk);
    Plan plan;
    plan.start = displaced;
    plan.goal = displaced;
    plan.controlled = controlled;
    plan.motion.law = TrapezoidalLaw{1e-3, 0.5};
    plan.motion.shaper = unit_shaper();
    plan.hold_time = 0.0;
    plan.min_tension = -1e9;
    auto gen = std::make_unique<SetpointGenerator>();
    ASSERT_EQ(gen->check_and_arm(robot, plan), Status::kOk);
    const VecF<double> weight = eq.free_motion.M_perp * gamma;  // modal coordinate y = γᵀM Δζ_f
    double previous = 0, first = -1, last = -1;
    int crossings = 0;
    const double f = eq.modal.frequencies_hz[mode];
    const int steps = static_cast<int>(12.0 / f * 1000);  // 12 periods at 1 kHz
    for (int k = 1; k <= steps; ++k) {
      Setpoint s;
      ASSERT_EQ(gen->process(k * 1e-3, s), Status::kOk);
      double y = 0;
      for (int j = 0; j < lambda; ++j)
        y += weight[j] * (s.pose[controlled.free_at(j)] - eq.pose[controlled.free_at(j)]);
      if (k > 1 && previous * y < 0) {
        const double tc = (k - 1) * 1e-3 + 1e-3 * previous / (previous - y);  // linear interpolation
        if (first < 0) first = tc;
        last = tc;
        ++crossings;
      }
      previous = y;
      EXPECT_LT((s.lengths - eq.lengths).cwiseAbs().maxCoeff(), 1e-5);  // the winches hold
    }
    ASSERT_GE(crossings, 10);
    const double measured = (crossings - 1) / (2.0 * (last - first));
    std::printf("%s mode %d: modal %.4f Hz, measured from the response %.4f Hz (%.3f%%)\n", GetParam().robot, mode + 1,
                f, measured, 100 * (measured - f) / f);
    EXPECT_NEAR(measured, f, 0.005 * f);
  }
}

INSTANTIATE_TEST_SUITE_P(Prototype, FreeOscillation,
                         ::testing::Values(Case{"unibo-4cable", test::pose(1.08, -0.17, -0.10, 0, 0, 0.07)},
                                           Case{"unibo-3cable", test::pose(1.07, -0.85, -0.40, 0, 0, 0)},
                                           Case{"unibo-2cable", test::pose(0.83, -0.54, -0.67, 0, 0, 0)}),
                         [](const auto& info) { return std::string(info.param.robot).substr(6); });

TEST(SetpointGenerator, PaperSection6ThreeLaws) {
  const Robot robot = test::load_robot("unibo-4cable");
  double residual[3][2];
  Status started[3];
  TensionPrediction p[3];
  const LawKind kinds[3] = {LawKind::kStandard, LawKind::kShaped, LawKind::kStandardLong};
  for (int k = 0; k < 3; ++k) {
    Plan plan;
    PlanReport report;
    ASSERT_EQ(plan_move(robot, section6(kinds[k]), plan, report), Status::kOk);
    EXPECT_NEAR(report.f_min, 1.19, 0.03);
    EXPECT_NEAR(report.f_max, 2.21, 0.03);
    auto gen = std::make_unique<SetpointGenerator>();
    started[k] = gen->check_and_arm(robot, plan, &p[k]);
    residual[k][0] = p[k].residual_amplitude[0];
    residual[k][1] = p[k].residual_amplitude[1];
    std::printf("law %d: duration %.3f s, residual e1 %.4f e2 %.4f rad, min tension", k, plan.motion.duration(),
                residual[k][0], residual[k][1]);
    for (int i = 0; i < 4; ++i) std::printf(" %.2f", p[k].min_tension[i]);
    std::printf(" N (%s)\n", status_name(started[k]));
    if (kinds[k] == LawKind::kShaped) {
      EXPECT_EQ(plan.motion.shaper.count, 4);
      EXPECT_NEAR(plan.motion.shaper.duration(), 0.882, 0.01);
    }
  }
  // STD_T swings the platform until cables go slack: refused, naming the cable and the time.
  EXPECT_EQ(started[0], Status::kSlackCable);
  EXPECT_LT(p[0].min_tension[p[0].worst_cable], 0.0);
  EXPECT_GT(p[0].worst_time, 1.5);
  // Same duration, shaped vs stretched: shaping leaves far less residual; both keep the cables taut.
  EXPECT_EQ(started[1], Status::kOk);
  EXPECT_EQ(started[2], Status::kOk);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(residual[1][j], 0.5 * residual[2][j]);
    EXPECT_LT(residual[2][j], 0.5 * residual[0][j]);
  }
  for (int i = 0; i < 4; ++i) EXPECT_GT(p[1].min_tension[i], 5.0);
}

TEST(SetpointGenerator, StreamIsConsistentAndEndsAtTheGoal) {
  const Robot robot = test::load_robot("unibo-4cable");
  Plan plan;
  PlanReport report;
  ASSERT_EQ(plan_move(robot, section6(LawKind::kShaped), plan, report), Status::kOk);
  plan.stream_tensions = true;
  auto gen = std::make_unique<SetpointGenerator>();
  ASSERT_EQ(gen->check_and_arm(robot, plan), Status::kOk);
  Setpoint previous;
  ASSERT_EQ(gen->process(0.0, previous), Status::kOk);
  EXPECT_LT((previous.pose - plan.start).cwiseAbs().maxCoeff(), 1e-12);
  const int steps = static_cast<int>((plan.motion.duration() + 1.0) * 1000);
  for (int k = 1; k <= steps; ++k) {
    Setpoint s;
    ASSERT_EQ(gen->process(k * 1e-3, s), Status::kOk);
    // Lengths are the IK of the pose while moving; their rates integrate to their change.
    if (s.phase == Phase::kMoving && previous.phase == Phase::kMoving) {
      const VecN<double> mid = 0.5 * (s.length_rates + previous.length_rates);
      EXPECT_LT((s.lengths - previous.lengths - 1e-3 * mid).cwiseAbs().maxCoeff(), 2e-6);
    }
    for (int i = 0; i < 4; ++i) EXPECT_GT(s.tensions[i], 0.0);
    previous = s;
  }
  EXPECT_EQ(previous.phase, Phase::kHolding);
  for (int k : {0, 1, 2, 5}) EXPECT_NEAR(previous.pose[k], plan.goal[k], 5e-3);
  // Off-grid times from a real clock are fine (each process() lands on the nearest step)...
  auto jittery = std::make_unique<SetpointGenerator>();
  ASSERT_EQ(jittery->check_and_arm(robot, plan), Status::kOk);
  for (int k = 1; k < 500; ++k) {
    Setpoint j;
    ASSERT_EQ(jittery->process(k * 1e-3 + ((k * 7919) % 13) * 3e-5, j), Status::kOk) << k;
  }
  // ...but time does not run backwards, and jumps beyond the bounded step count are refused.
  Setpoint s;
  EXPECT_EQ(gen->process(0.5, s), Status::kTimeJump);
  EXPECT_EQ(gen->phase(), Phase::kIdle);
  ASSERT_EQ(jittery->process(0.5 + kMaxStepsPerPeriod * 1.1e-3, s), Status::kTimeJump);  // too far at once
}

TEST(SetpointGenerator, BadInputIsRefusedBeforeAnyMotion) {
  const Robot robot = test::load_robot("unibo-4cable");
  Plan plan;
  PlanReport report;
  // The goal outside the static workspace: named, and which end.
  MoveRequest far = section6(LawKind::kShaped);
  far.to = test::pose(4.0, 3.0, -0.5, 0, 0, 0);
  EXPECT_EQ(plan_move(robot, far, plan, report), Status::kSlackCable);
  EXPECT_EQ(report.failed_end, 1);
  MoveRequest nan = section6(LawKind::kShaped);
  nan.from[1] = std::nan("");
  EXPECT_EQ(plan_move(robot, nan, plan, report), Status::kNotFinite);
  MoveRequest limits = section6(LawKind::kShaped);
  limits.use_limits = true;  // zero limits: impossible
  EXPECT_EQ(plan_move(robot, limits, plan, report), Status::kInvalidArgument);
  MoveRequest bad_law = section6(LawKind::kShaped);
  bad_law.alpha = 0.7;
  EXPECT_EQ(plan_move(robot, bad_law, plan, report), Status::kInvalidArgument);
  ASSERT_EQ(plan_move(robot, section6(LawKind::kShaped), plan, report), Status::kOk);
  auto gen = std::make_unique<SetpointGenerator>();
  Plan broken = plan;
  broken.control_period = 0.0;
  EXPECT_EQ(gen->check_and_arm(robot, broken), Status::kInvalidArgument);
  broken = plan;
  broken.goal[0] = std::nan("");
  EXPECT_EQ(gen->check_and_arm(robot, broken), Status::kNotFinite);
  Setpoint s;
  EXPECT_EQ(gen->process(0.0, s), Status::kWrongState);  // not started
  ASSERT_EQ(gen->check_and_arm(robot, plan), Status::kOk);
  EXPECT_EQ(gen->process(std::nan(""), s), Status::kNotFinite);
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {

// Planning splits into one analysis of the move and cheap laws: each law made from the shared
// analysis is exactly the plan that plan_move makes on its own.
TEST(Planner, LawsFromOneAnalysisAreThePlansOfPlanMove) {
  const Robot robot = test::load_robot("unibo-4cable");
  MoveRequest r;
  r.from = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
  r.to = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);
  default_controlled_split(4, r.controlled);
  MoveAnalysis analysis;
  PlanReport report;
  ASSERT_EQ(analyse_move(robot, r, analysis, report), Status::kOk);
  EXPECT_NEAR(analysis.f_min, 1.0821, 1e-4);  // ε3 linear along the path (MoveRequest's default)
  for (LawKind kind : {LawKind::kStandard, LawKind::kShaped, LawKind::kStandardLong}) {
    for (ShaperKind shaper : {ShaperKind::kMulti, ShaperKind::kBand, ShaperKind::kZvd}) {
      r.kind = kind;
      r.shaper = shaper;
      Plan from_analysis, direct;
      PlanReport a, b;
      ASSERT_EQ(plan_law(r, analysis, from_analysis, a), Status::kOk);
      ASSERT_EQ(plan_move(robot, r, direct, b), Status::kOk);
      EXPECT_EQ(from_analysis.start, direct.start);
      EXPECT_EQ(from_analysis.goal, direct.goal);
      EXPECT_EQ(from_analysis.motion.law.T, direct.motion.law.T);
      ASSERT_EQ(from_analysis.motion.shaper.count, direct.motion.shaper.count);
      for (int i = 0; i < direct.motion.shaper.count; ++i) {
        EXPECT_EQ(from_analysis.motion.shaper.impulses[i].t, direct.motion.shaper.impulses[i].t);
        EXPECT_EQ(from_analysis.motion.shaper.impulses[i].a, direct.motion.shaper.impulses[i].a);
      }
      EXPECT_EQ(a.predicted_residual, b.predicted_residual);
    }
  }
  // A law needs no robot: bad law parameters are refused without touching the analysis.
  r.alpha = 0.7;
  Plan p;
  EXPECT_EQ(plan_law(r, analysis, p, report), Status::kInvalidArgument);
}

}  // namespace
}  // namespace cdpr
