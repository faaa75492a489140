// The planner's internal dynamics (eq. 68) are the zero dynamics of the controlled point, and they
// can be unstable where the equilibrium with held lengths is stable: a user's camera rig (4 cables,
// the camera putting G 8 cm below the attachment plane, P on that plane) diverged in 40 ms for every
// law. The figures of the linearisation at rest, the refusal by name when P is kept, the plan with
// the centre of mass prescribed instead, and the static invariance under a move of P.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cdpr/dynamics/internal_dynamics_stability.hpp"
#include "cdpr/kinematics/cable_lines.hpp"
#include "cdpr/kinematics/platform_origin.hpp"
#include "cdpr/motion/planner.hpp"
#include "program_runner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

Robot user_robot(const char* name) {
  const auto r = host::load_robot_file(test::source_path(std::string("tests/data/user_robots/") + name + ".yaml"));
  EXPECT_TRUE(r) << r.error().message;
  return r ? r->robot : Robot{};
}

ZeroDynamics zero_at(const Robot& robot, const Vec6<double>& pose, Vec6<double>* equilibrium = nullptr) {
  EquilibriumAnalysis eq;
  EXPECT_EQ(analyse_at_controlled(robot, test::controlled(robot.n), pose, AnalysisOptions{}, eq), Status::kOk);
  EXPECT_TRUE(eq.modal.stable);
  ZeroDynamics z;
  EXPECT_EQ(zero_dynamics_at_rest(robot, test::controlled(robot.n), eq.pose, z), Status::kOk);
  if (equilibrium) *equilibrium = eq.pose;
  return z;
}

// The camera rig at (1.2, 1.0, 1.5): eigenvalues of M_f⁻¹ ∂(Ξ⊥ᵀ f)/∂ζ_f of about +1434 and −330 s⁻² with
// P on the attachment plane, −313 and −185 with P at G; the paper's robot at ζ_s: −145 and −62.
TEST(ZeroDynamics, CamrigIsUnstableWithPAndStableWithTheCentreOfMass) {
  const Robot rig = user_robot("user-4cable-camrig");
  Vec6<double> eq;
  const ZeroDynamics p = zero_at(rig, test::pose(1.2, 1.0, 1.5, 0, 0, 0), &eq);
  EXPECT_FALSE(p.stable);
  EXPECT_NEAR(p.real[1], 1434.0, 15.0);
  EXPECT_NEAR(p.real[0], -330.0, 5.0);
  EXPECT_NEAR(p.growth_rate, std::sqrt(p.real[1]), 1e-9);
  const Robot at_g = with_origin(rig, rig.com);
  const ZeroDynamics g = zero_at(at_g, pose_of_point(rig.angles, eq, rig.com));
  EXPECT_TRUE(g.stable);
  EXPECT_NEAR(g.real[0], -313.2, 4.0);
  EXPECT_NEAR(g.real[1], -185.0, 4.0);
  const Robot paper = test::load_robot("unibo-4cable");
  const ZeroDynamics s = zero_at(paper, test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12));
  EXPECT_TRUE(s.stable);
  EXPECT_NEAR(s.real[0], -145.1, 2.0);
  EXPECT_NEAR(s.real[1], -61.7, 2.0);
  std::printf(
      "camrig, P on the attachments: %.1f, %.1f 1/s^2 (growth %.1f /s); P at G: %.1f, %.1f; paper at zeta_s: %.1f, "
      "%.1f\n",
      p.real[0], p.real[1], p.growth_rate, g.real[0], g.real[1], s.real[0], s.real[1]);
}

MoveRequest camrig_move(LawKind kind) {
  MoveRequest r;
  r.from = test::pose(1.2, 1.0, 1.5, 0, 0, 0);
  r.to = test::pose(2.8, 2.0, 1.2, 0, 0, 0);
  r.controlled = test::controlled(4);
  r.kind = kind;
  r.T = 1.5;
  return r;
}

// Kept P: the planner refuses before integrating, by name; forced through, the generator's run-away
// is kDiverged with the coordinate and the time, not NaN tensions.
TEST(ZeroDynamics, KeptPIsRefusedAndItsIntegrationDivergesByName) {
  const Robot rig = user_robot("user-4cable-camrig");
  MoveRequest r = camrig_move(LawKind::kShaped);
  r.point_choice = PointChoice::kAsGiven;
  Plan plan;
  PlanReport report;
  EXPECT_EQ(plan_move(rig, r, plan, report), Status::kUnstableZeroDynamics);
  EXPECT_TRUE(report.origin_zero_dynamics.checked);
  EXPECT_FALSE(report.origin_zero_dynamics.stable);
  EXPECT_GT(report.origin_zero_dynamics.worst.growth_rate, 20.0);
  r.point_choice = PointChoice::kStable;
  ASSERT_EQ(plan_move(rig, r, plan, report), Status::kOk);
  plan.controlled_point.setZero();  // what the planner did before: P prescribed
  SetpointGenerator gen;
  TensionPrediction p;
  EXPECT_EQ(gen.check_and_arm(rig, plan, &p), Status::kDiverged);
  EXPECT_TRUE(p.diverged_coordinate == 3 || p.diverged_coordinate == 4) << p.diverged_coordinate;
  EXPECT_GT(p.diverged_time, 0.0);
  EXPECT_LT(p.diverged_time, 0.5);
  EXPECT_EQ(gen.phase(), Phase::kIdle);
}

// The default: the same poses planned with G prescribed; every law finite, the shaped one accepted,
// the stream's poses P's (the first is the start, the last near the goal).
TEST(ZeroDynamics, CamrigPlansWithTheCentreOfMassAndReportsPsPoses) {
  const Robot rig = user_robot("user-4cable-camrig");
  for (LawKind kind : {LawKind::kStandard, LawKind::kShaped, LawKind::kStandardLong}) {
    Plan plan;
    PlanReport report;
    ASSERT_EQ(plan_move(rig, camrig_move(kind), plan, report), Status::kOk);
    EXPECT_EQ(report.point, ControlledPoint::kCentreOfMass);
    EXPECT_NEAR((plan.controlled_point - rig.com).norm(), 0.0, 1e-12);
    EXPECT_TRUE(report.zero_dynamics.stable);
    SetpointGenerator gen;
    TensionPrediction p;
    const Status st = gen.check_and_arm(rig, plan, &p);
    EXPECT_TRUE(st == Status::kOk || st == Status::kSlackCable) << status_name(st);
    EXPECT_TRUE(p.min_tension.allFinite());
    EXPECT_TRUE(p.residual_amplitude.allFinite());
    EXPECT_LT(p.residual_amplitude.maxCoeff(), 0.5);
    EXPECT_GT(p.min_tension.minCoeff(), -1e3);
    if (kind == LawKind::kShaped) {
      EXPECT_EQ(st, Status::kOk);
      Setpoint s;
      ASSERT_EQ(gen.process(0.0, s), Status::kOk);
      EXPECT_LT((s.pose - plan.start).norm(), 1e-9);
      for (int k = 1; k * plan.control_period <= plan.motion.duration() + 1.0; ++k)
        ASSERT_EQ(gen.process(k * plan.control_period, s), Status::kOk);
      EXPECT_LT((s.pose.head<3>() - plan.goal.head<3>()).norm(), 0.02);
    }
  }
}

// Moving P (attachments, G and the wrench's point re-expressed; the inertia about G unchanged)
// changes no static result at the same physical pose: equilibrium, tensions, frequencies.
TEST(ZeroDynamics, MovingPChangesNoStaticResult) {
  const char* robots[] = {"unibo-4cable", "unibo-3cable", "unibo-2cable"};
  const Vec6<double> poses[] = {test::pose(1.08, -0.17, -0.10, 0, 0, 0.07), test::pose(1.07, -0.85, -0.40, 0, 0, 0),
                                test::pose(0.83, -0.54, -0.67, 0, 0, 0)};
  const Vec3<double> shifts[] = {Vec3<double>(0, 0, 0.2), Vec3<double>(0.05, -0.1, -0.3),
                                 Vec3<double>(-0.2, 0.1, 0.05)};
  int checked = 0;
  for (int k = 0; k < 3; ++k) {
    const Robot robot = test::load_robot(robots[k]);
    EquilibriumAnalysis a;
    ASSERT_EQ(analyse_at_controlled(robot, test::controlled(robot.n), poses[k], AnalysisOptions{}, a), Status::kOk);
    for (const Vec3<double>& c : shifts) {
      const Robot moved = with_origin(robot, c);
      ASSERT_TRUE(validate_robot(moved).ok());
      // From the same lengths: the same physical equilibrium.
      EquilibriumAnalysis b;
      ASSERT_EQ(analyse_at_lengths(moved, a.lengths, pose_of_point(robot.angles, a.pose, c), AnalysisOptions{}, b),
                Status::kOk);
      EXPECT_LT((pose_from_point(robot.angles, b.pose, c) - a.pose).norm(), 1e-8);
      EXPECT_LT((b.tensions - a.tensions).norm(), 1e-6 * a.tensions.norm());
      EXPECT_LT((b.modal.frequencies_hz - a.modal.frequencies_hz).cwiseAbs().maxCoeff(), 1e-7);
      // With the moved point's controlled coordinates held at that pose: the same equilibrium.
      EquilibriumAnalysis e;
      ASSERT_EQ(analyse_at_controlled(moved, test::controlled(robot.n), pose_of_point(robot.angles, a.pose, c),
                                      AnalysisOptions{}, e),
                Status::kOk);
      EXPECT_LT((pose_from_point(robot.angles, e.pose, c) - a.pose).norm(), 1e-8);
      EXPECT_LT((e.tensions - a.tensions).norm(), 1e-6 * a.tensions.norm());
      EXPECT_LT((e.modal.frequencies_hz - a.modal.frequencies_hz).cwiseAbs().maxCoeff(), 1e-7);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 9);
}

// The user's file through the CLI: an accepted law, finite numbers, and the words for the point.
TEST(ZeroDynamics, CamrigPlanThroughTheCli) {
  const std::string file = test::source_path("tests/data/user_robots/user-4cable-camrig.yaml");
  const auto r = test::run_program(
      CDPR_CLI, "plan --robot " + file + " --from 1.2 1.0 1.5 0 0 0 --to 2.8 2.0 1.2 0 0 0 --T 1.5 --json", 0.0,
      test::Output::kStdout);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["controlled_point"]["point"], "centre_of_mass");
  EXPECT_FALSE(j["controlled_point"]["origin_zero_dynamics"]["stable"].get<bool>());
  EXPECT_NE(j["controlled_point"]["text"].get<std::string>().find("unstable"), std::string::npos);
  int accepted = 0;
  for (const auto& law : j["laws"]) {
    accepted += law["status"] == "ok";
    for (const auto& v : law["min_tension"]) {
      EXPECT_TRUE(std::isfinite(v.get<double>()));
      EXPECT_LT(std::fabs(v.get<double>()), 1e3);
    }
    for (const auto& v : law["residual_amplitude"]) EXPECT_LT(v.get<double>(), 0.5);
  }
  EXPECT_GE(accepted, 1);
  EXPECT_EQ(j["recommended"].is_null(), false);
  // Kept P: refused by name, no numbers.
  const auto kept = test::run_program(
      CDPR_CLI, "plan --robot " + file + " --from 1.2 1.0 1.5 0 0 0 --to 2.8 2.0 1.2 0 0 0 --keep-point --json", 0.0,
      test::Output::kStdout);
  EXPECT_NE(kept.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(kept.out)["status"], "kUnstableZeroDynamics");
}

// The user's 5-cable rig: the attachments a scaled copy of the pulley layout, so at every level pose
// the five cable lines meet in one point (the centre of the scaling) and Ξ has rank 3 + 0 < 5; tilted
// (e3 0.2) they no longer do. The workspace says so and names the cables; the working rig of
// targets/robots has equilibria once the held angles are searched.
TEST(FiveCables, SimilarLayoutIsSingularBecauseTheLinesMeetInAPoint) {
  const Robot rig = user_robot("user-5cable-camrig");
  for (const Vec6<double>& pose : {test::pose(1.5, 1.2, 1.8, 0, 0, 0), test::pose(2.5, 1.0, 1.2, 0, 0, 0)}) {
    PoseKinematics<double> kin;
    ASSERT_EQ(compute_pose_kinematics(rig, pose, kin), Status::kOk);
    CableConcurrency c;
    cable_concurrency(kin, 0.01, c);
    EXPECT_EQ(c.count, 5);
    EquilibriumAnalysis eq;
    EXPECT_EQ(analyse_at_controlled(rig, test::controlled(5), pose, AnalysisOptions{}, eq), Status::kSingular);
  }
  PoseKinematics<double> kin;
  ASSERT_EQ(compute_pose_kinematics(rig, test::pose(1.5, 1.2, 1.8, 0, 0, 0.2), kin), Status::kOk);
  CableConcurrency tilted;
  cable_concurrency(kin, 0.01, tilted);
  EXPECT_LT(tilted.count, 4);

  const std::string user = test::source_path("tests/data/user_robots/user-5cable-camrig.yaml");
  const auto map =
      test::run_program(CDPR_CLI, "workspace --robot " + user + " --grid 5 --z 1.5 --json", 0.0, test::Output::kStdout);
  ASSERT_EQ(map.exit_code, 0) << map.out;
  const auto j = nlohmann::json::parse(map.out);
  EXPECT_NE(j["singular"].get<std::string>().find("the lines of cables 1 2 3 4 5 meet in one point"), std::string::npos)
      << j["singular"];
  const auto searched =
      test::run_program(CDPR_CLI,
                        "workspace --robot " + test::source_path("targets/robots/camrig-5cable.yaml") +
                            " --grid 5 --z 1.5 --search-angles --angle-step 0.2 --json",
                        0.0, test::Output::kStdout);
  ASSERT_EQ(searched.exit_code, 0) << searched.out;
  const auto k = nlohmann::json::parse(searched.out);
  EXPECT_GE(k["feasible"].get<int>(), 5);  // 6 of 25 over the whole room (edges included) at z 1.5
  EXPECT_TRUE(k["held_angles_searched"].get<bool>());
}

// tune obeys the programs' winch limits: under a tighter speed limit its best move's peak cable speed
// stays within it, and the commands it prints carry the poses and the limits (runnable as printed).
TEST(Tools, TuneObeysTheWinchLimitsAndPrintsRunnableCommands) {
  const std::string user = test::source_path("tests/data/user_robots/user-3cable-b.yaml");
  const std::string search =
      "tune --robot " + user +
      " --from 0.2 -0.5 0.8 0 0 0 --to 0.5 -0.2 1.2 0 0 0 --max-residual 0.03 --alpha 0.5 --shapers ei "
      "--tolerances 0.1 --T-steps 5 --refine 3 --jobs 1 --json";
  const auto free = nlohmann::json::parse(test::run_program(CDPR_CLI, search, 0.0, test::Output::kStdout).out);
  ASSERT_EQ(free["status"], "ok") << free.dump();
  const double fast = free["best"]["peak_cable_speed"].get<double>();
  EXPECT_LE(fast, 1.5);
  const std::string cmd = free["best"]["sim_command"].get<std::string>();
  EXPECT_NE(cmd.find("--from 0.2 -0.5 0.8 0 0 0 --to 0.5 -0.2 1.2 0 0 0"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find("--max-cable-speed 1.5 --max-cable-accel 10"), std::string::npos) << cmd;
  EXPECT_EQ(cmd.find("..."), std::string::npos) << cmd;
  char limit[64];
  std::snprintf(limit, sizeof limit, " --max-cable-speed %.3f", 0.8 * fast);
  const auto slow = nlohmann::json::parse(test::run_program(CDPR_CLI, search + limit, 0.0, test::Output::kStdout).out);
  if (slow["status"] == "ok") {
    EXPECT_LE(slow["best"]["peak_cable_speed"].get<double>(), 0.8 * fast + 1e-9);
    EXPECT_GT(slow["best"]["duration"].get<double>(), free["best"]["duration"].get<double>());
  } else {
    EXPECT_EQ(slow["status"], "kRefused");
  }
}

// A value for a free coordinate is warned about; workspace takes --controlled.
TEST(Tools, FreeValuesAreWarnedAndWorkspaceTakesControlled) {
  const std::string rig = test::source_path("tests/data/user_robots/user-4cable-camrig.yaml");
  const auto warned =
      test::run_program(CDPR_CLI, "freq --robot " + rig + " --pose 1.2 1.0 1.5 0.5 0 0", 0.0, test::Output::kBoth);
  EXPECT_EQ(warned.exit_code, 0) << warned.out;
  EXPECT_NE(warned.out.find("--pose: e1 0.5 is a free coordinate of this robot (x y z e3 are held)"), std::string::npos)
      << warned.out;
  const auto quiet =
      test::run_program(CDPR_CLI, "freq --robot " + rig + " --pose 1.2 1.0 1.5 0 0 0", 0.0, test::Output::kBoth);
  EXPECT_EQ(quiet.out.find("is a free coordinate"), std::string::npos) << quiet.out;
  const auto map = test::run_program(
      CDPR_CLI, "workspace --robot " + rig + " --grid 3 --z 1.5 --controlled x y z e2 --angles 0.1 --json", 0.0,
      test::Output::kStdout);
  ASSERT_EQ(map.exit_code, 0) << map.out;
  const auto j = nlohmann::json::parse(map.out);
  for (const auto& p : j["slices"][0]["points"]) EXPECT_DOUBLE_EQ(p["pose"][4].get<double>(), 0.1);
  const auto bad =
      test::run_program(CDPR_CLI, "workspace --robot " + rig + " --controlled x y --json", 0.0, test::Output::kStdout);
  EXPECT_NE(bad.exit_code, 0);
}

}  // namespace
}  // namespace cdpr
