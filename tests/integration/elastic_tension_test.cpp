// The elastic tension prediction (dynamics/cable_elasticity.hpp) against the host plant, which is
// written independently of it (Newton–Euler on tension-only springs, RK4):
//  - its axial modes are the plant's fast linearised modes;
//  - for EA → ∞ with drives that follow the lengths exactly it is today's rigid prediction;
//  - Section VI's laws through the whole simulation (controller, CSP drives, plant) across EA, on the
//    prototype's 4096-count winches and on fine encoders: the predicted minimum tension of every taut
//    cable within the model's stated margin (2.5 N) of the plant's, and beyond it the verdict (slack
//    or not) the plant's;
//  - seeded random moves on the three prototypes: no accepted move slackens in the plant.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "cdpr/control/move_check.hpp"
#include "cdpr/dynamics/cable_elasticity.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/host/sim/plant.hpp"
#include "cdpr/host/sim/simulation.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

const Vec6<double> kFrom = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kTo = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);

Robot with_encoder(Robot robot, int counts_per_rev) {
  for (int i = 0; i < robot.n; ++i) robot.cables[i].winch.counts_per_rev = counts_per_rev;
  return robot;
}

MoveRequest section6(const Robot& robot, LawKind kind, const CableElasticity& e) {
  MoveRequest r;
  r.from = kFrom;
  r.to = kTo;
  r.controlled = test::controlled(robot.n);
  r.kind = kind;
  r.frequency_angle_law = AngleLaw::kHoldMean;
  r.elasticity = e;
  return r;
}

// The plant's fast modes are the filter's axial modes (the plant linearised by central differences,
// with its prestretch and geometric stiffness: within 3 %).
TEST(ElasticTension, AxialModesAreThePlantsFastModes) {
  const Robot robot = test::load_robot("unibo-4cable");
  EquilibriumAnalysis eq;
  ASSERT_EQ(analyse_at_controlled(robot, test::controlled(4), kFrom, {}, eq), Status::kOk);
  PoseKinematics<double> kin;
  ASSERT_EQ(compute_pose_kinematics(robot, eq.pose, kin), Status::kOk);
  for (double ea : {1e5, 1e6, 1e7}) {
    host::PlantSettings ps;
    ps.ea = ea;
    ps.cable_damping = 0.0;
    ps.linear_damping = ps.angular_damping = 0.0;
    host::Plant plant;
    const host::Error init_error = plant.init(robot, ps, 1e-3, eq.lengths, eq.pose);
    ASSERT_FALSE(init_error) << init_error.message;
    const Eigen::EigenSolver<Eigen::MatrixXd> eig(plant.linearised(eq.lengths.data()), false);
    std::vector<double> w;
    for (int k = 0; k < 12; ++k)
      if (eig.eigenvalues()[k].imag() > 0) w.push_back(eig.eigenvalues()[k].imag());
    std::sort(w.begin(), w.end());
    ASSERT_EQ(w.size(), 6u);
    AxialModes modes;
    ASSERT_EQ(axial_modes(robot, CableElasticity{ea, 0.05}, kin.R, kin.Xi, eq.lengths, modes), Status::kOk);
    ASSERT_EQ(modes.n, 4);
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(modes.omega[j] / w[2 + j], 1.0, 0.03) << "EA " << ea << " mode " << j;
      EXPECT_GT(modes.zeta[j], 0.0);
      EXPECT_LT(modes.zeta[j], 0.2);
    }
    std::printf("EA %.0e N: axial modes %.2f %.2f %.2f %.2f Hz, the plant's %.2f %.2f %.2f %.2f Hz\n", ea,
                modes.omega[0] / (2 * kPi), modes.omega[1] / (2 * kPi), modes.omega[2] / (2 * kPi),
                modes.omega[3] / (2 * kPi), w[2] / (2 * kPi), w[3] / (2 * kPi), w[4] / (2 * kPi), w[5] / (2 * kPi));
  }
}

// With drives that follow the generator's lengths exactly, stiffer cables bring the elastic minimum
// tensions to the rigid ones (the error falls like 1/sqrt(EA)); rigid (EA = 0) is today's prediction.
TEST(ElasticTension, RigidLimitIsTodaysPrediction) {
  const Robot robot = test::load_robot("unibo-4cable");
  double previous = 1e300;
  for (double ea : {1e6, 1e8, 1e10, 1e12}) {
    CableElasticity e{ea, 0.05};
    e.csp_drives = false;
    Plan plan;
    PlanReport report;
    MoveRequest r = section6(robot, LawKind::kShaped, e);
    r.min_tension = -1e9;  // the prediction, whatever it says
    ASSERT_EQ(plan_move(robot, r, plan, report), Status::kOk);
    SetpointGenerator gen;
    TensionPrediction p;
    ASSERT_EQ(gen.check_and_arm(robot, plan, &p), Status::kOk);
    ASSERT_TRUE(p.elastic);
    const double error = (p.min_tension - p.rigid_min_tension).cwiseAbs().maxCoeff();
    std::printf("EA %.0e N, smooth drives: minimum tensions within %.4f N of the rigid ones\n", ea, error);
    EXPECT_LT(error, previous);
    previous = error;
  }
  EXPECT_LT(previous, 0.05);
  // Rigid: exactly the internal dynamics' tensions.
  Plan plan;
  PlanReport report;
  ASSERT_EQ(plan_move(robot, section6(robot, LawKind::kShaped, CableElasticity{}), plan, report), Status::kOk);
  SetpointGenerator gen;
  TensionPrediction p;
  ASSERT_EQ(gen.check_and_arm(robot, plan, &p), Status::kOk);
  EXPECT_FALSE(p.elastic);
  EXPECT_EQ(p.min_tension, p.rigid_min_tension);
  EXPECT_NEAR(p.min_tension[1], 11.51, 0.01);  // Section VI, STD_T-IS, cable 2
}

// A move through the whole simulation; what the plant did and what was predicted.
struct PlantRun {
  TensionPrediction predicted;
  VecN<double> plant_min;
  double slack_time[kMaxCables] = {};
  bool accepted = false;
};

bool run_in_plant(const Robot& robot, const Vec6<double>& from, const MoveRequest& request, double ea, PlantRun& out,
                  double speed = 2.0, double accel = 10.0) {
  host::SimulationConfig sc;
  sc.controller = control::make_controller_config(robot, 1000.0, bus::WinchLimits{speed, accel});
  sc.plant.ea = ea;
  EquilibriumAnalysis start;
  if (analyse_at_controlled(robot, request.controlled, from, {}, start) != Status::kOk) return false;
  host::Simulation sim;
  if (sim.init(robot, sc, start.pose, start.lengths)) return false;
  for (int k = 0; k < 3000 && sim.controller().state() != control::ControllerState::kHolding; ++k) sim.process();
  if (sim.controller().state() != control::ControllerState::kHolding) return false;
  MoveRequest r = request;
  r.from = start.pose;
  Plan plan;
  PlanReport report;
  if (plan_move(robot, r, plan, report) != Status::kOk) return false;
  // Judged at the requested minimum; run whatever the verdict (the plant's side of the comparison).
  control::CheckedMove judged;
  out.accepted = control::check_move(robot, sim.controller().limits(), plan, judged) == Status::kOk;
  out.predicted = judged.report().tensions;
  Plan anyway = plan;
  anyway.min_tension = -1e9;
  control::CheckedMove move;
  if (control::check_move(robot, sim.controller().limits(), anyway, move) != Status::kOk) return false;
  if (sim.controller().submit(move) != Status::kOk) return false;
  sim.reset_stats();
  const long cycles = static_cast<long>((plan.motion.duration() + plan.hold_time) / sim.period()) + 50;
  for (long k = 0; k < cycles; ++k)
    if (sim.process() != Status::kOk) return false;
  out.plant_min = sim.stats().min_tension;
  for (int i = 0; i < robot.n; ++i) out.slack_time[i] = sim.stats().slack_time[i];
  return true;
}

// Section VI's shaped and long trapezoid through the plant from a soft polymer cable to steel-like
// stiffness (the fine-encoder robot isolates the axial ringing from the 31 µm count of the prototype's
// winches, which alone slackens steel-like cables: predicted, and seen in the plant).
TEST(ElasticTension, PredictionFollowsThePlantAcrossEA) {
  struct Case {
    int counts_per_rev;
    double ea;
  };
  const Case cases[] = {{4096, 1e5}, {4096, 3e5}, {4096, 1e7}, {1 << 20, 1e5}, {1 << 20, 1e6}, {1 << 20, 1e7}};
  int compared = 0;
  const double tolerance = CableElasticity{}.margin;
  for (const Case& c : cases) {
    const Robot robot = with_encoder(test::load_robot("unibo-4cable"), c.counts_per_rev);
    for (LawKind kind : {LawKind::kShaped, LawKind::kStandardLong}) {
      PlantRun run;
      ASSERT_TRUE(run_in_plant(robot, kFrom, section6(robot, kind, CableElasticity{c.ea, 0.05}), c.ea, run));
      std::printf("%7d counts/rev, EA %.0e N, %-8s:", c.counts_per_rev, c.ea,
                  kind == LawKind::kShaped ? "STD_T-IS" : "STD_T+dT");
      for (int i = 0; i < robot.n; ++i) {
        const double predicted = run.predicted.min_tension[i], plant = run.plant_min[i];
        std::printf("  %d: %7.2f / %6.2f N (rigid %5.2f, slack %2.0f ms)", i + 1, predicted, plant,
                    run.predicted.rigid_min_tension[i], 1e3 * run.slack_time[i]);
        if (plant > 0.5) {
          EXPECT_NEAR(predicted, plant, tolerance) << "cable " << i + 1;
          ++compared;
        }
        if (predicted > tolerance)
          EXPECT_EQ(run.slack_time[i], 0.0) << "cable " << i + 1 << ": predicted taut, slack in the plant";
        if (predicted < -tolerance)
          EXPECT_GT(run.slack_time[i], 0.0) << "cable " << i + 1 << ": predicted slack, taut in the plant";
      }
      std::printf("\n");
    }
  }
  EXPECT_GT(compared, 25);
}

// A jerk-limited base law (acceleration ramps of 0.1 s, about one period of the slowest axial mode)
// stops STD_{T+dT}'s ringing: cable 4, slack for 20 ms after the plain trapezoid, stays taut in the
// plant, and the prediction sees it (the move 0.1 s longer, the residual about as large: its peak
// |free coordinate - goal| after arrival 0.0423 rad against 0.0390 for the plain trapezoid).
TEST(ElasticTension, JerkLimitStopsTheRinging) {
  const Robot robot = test::load_robot("unibo-4cable");
  const CableElasticity e{1e5, 0.05};
  PlantRun plain, smooth;
  MoveRequest r = section6(robot, LawKind::kStandardLong, e);
  ASSERT_TRUE(run_in_plant(robot, kFrom, r, 1e5, plain));
  r.jerk_time = 0.1;
  ASSERT_TRUE(run_in_plant(robot, kFrom, r, 1e5, smooth));
  EXPECT_GT(plain.slack_time[3], 0.01);
  EXPECT_EQ(smooth.slack_time[3], 0.0);
  EXPECT_GT(smooth.plant_min[3], plain.plant_min[3] + 0.5);
  EXPECT_GT(smooth.predicted.min_tension[3], plain.predicted.min_tension[3] + 5.0);
  EXPECT_LE(smooth.predicted.residual_amplitude.maxCoeff(), 1.15 * plain.predicted.residual_amplitude.maxCoeff());
  std::printf(
      "STD_T+dT, cable 4: plain trapezoid %.2f N predicted, %.2f N in the plant (slack %.0f ms); "
      "jerk time 0.1 s: %.2f N predicted, %.2f N in the plant\n",
      plain.predicted.min_tension[3], plain.plant_min[3], 1e3 * plain.slack_time[3], smooth.predicted.min_tension[3],
      smooth.plant_min[3]);
}

// Seeded random moves around each prototype's workspace at the default EA: every move the planner
// accepts (elastic prediction, minimum 1 N plus the margin) stays above 1 N in the plant.
struct Workspace {
  const char* name;
  Vec6<double> from, to;
};
const Workspace kRobots[] = {
    {"unibo-4cable", kFrom, kTo},
    {"unibo-3cable", test::pose(1.07, -0.85, -0.40, 0, 0, 0), test::pose(1.22, -0.70, -0.32, 0, 0, 0)},
    {"unibo-2cable", test::pose(0.83, -0.54, -0.67, 0, 0, 0), test::pose(1.03, -0.54, -0.55, 0, 0, 0)},
};

class RandomMovesInThePlant : public ::testing::TestWithParam<Workspace> {};

TEST_P(RandomMovesInThePlant, NoAcceptedMoveSlackens) {
  const Robot robot = test::load_robot(GetParam().name);
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), duration(0.5, 2.5), alpha(0.1, 0.5);
  const int n = robot.n;
  const CoordinateSplit c = test::controlled(n);
  const Vec6<double> centre = 0.5 * (GetParam().from + GetParam().to);
  int accepted = 0, refused = 0, refused_rigid_accepted = 0, refused_and_slack = 0, unusable = 0;
  double lowest = 1e300;
  for (int trial = 0; trial < 40; ++trial) {
    Vec6<double> from = centre, to = centre;
    for (int k = 0; k < n; ++k) {
      const int i = c.dependent_at(k);
      const double span = i < 3 ? 0.35 : 0.1;  // m or rad
      from[i] = centre[i] + span * unit(rng);
      to[i] = centre[i] + span * unit(rng);
    }
    MoveRequest r;
    r.from = from;
    r.to = to;
    r.controlled = c;
    r.kind = trial % 2 == 0 ? LawKind::kStandardLong : LawKind::kShaped;
    r.T = duration(rng);
    r.alpha = alpha(rng);
    r.hold_time = 1.0;
    r.elasticity = CableElasticity{1e5, 0.05};
    PlantRun run;
    if (!run_in_plant(robot, from, r, 1e5, run, 3.0, 20.0)) {
      ++unusable;  // an end outside the workspace, or a winch limit
      continue;
    }
    double slack = 0.0;
    for (int i = 0; i < n; ++i) slack += run.slack_time[i];
    if (!run.accepted) {
      ++refused;
      if (run.predicted.rigid_min_tension.minCoeff() >= 1.0) ++refused_rigid_accepted;
      if (slack > 0.0) ++refused_and_slack;
      continue;
    }
    ++accepted;
    EXPECT_EQ(slack, 0.0) << "trial " << trial << ": an accepted move went slack in the plant";
    EXPECT_GE(run.plant_min.minCoeff(), r.min_tension) << "trial " << trial;
    lowest = std::fmin(lowest, run.plant_min.minCoeff());
  }
  std::printf(
      "random moves in the plant, %s: %d accepted (lowest tension in the plant %.2f N), %d refused "
      "(%d that the rigid prediction accepted; %d of the refused went slack), %d not plannable\n",
      GetParam().name, accepted, lowest, refused, refused_rigid_accepted, refused_and_slack, unusable);
  EXPECT_GT(accepted, 10);
}

INSTANTIATE_TEST_SUITE_P(Prototypes, RandomMovesInThePlant, ::testing::ValuesIn(kRobots),
                         [](const auto& info) { return std::string(info.param.name).substr(6); });

}  // namespace
}  // namespace cdpr
