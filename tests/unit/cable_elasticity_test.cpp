// The elastic tension filter's modes (dynamics/cable_elasticity.cpp) along real dry runs: the filter
// carries the last period's modes to each sample by Jacobi rotations and each mode's cos, sin and exp
// by the angle-addition formulas; axial_modes() decomposes B there from scratch with Eigen's solver.
// At every sample of shaped moves on the 2-, 3- and 4-cable prototypes and the 4- and 5-cable camera
// rigs, across EA 1e5-1e7 N, the two give the same frequencies (1e-12) and damping ratios
// (1e-10), in ascending order; a sample far from the last (no rotation carries the modes there) is
// decomposed afresh. The inverse mass the cables see, Ξ M⁻¹ Ξᵀ in closed form, against M of eq. 25
// factorised. (The tensions against the recorded stream, which Eigen's solver and libm made
// at every period: tests/integration/setpoint_stream_test.cpp, 1e-8 N.)
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include <cmath>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "cdpr/dynamics/cable_elasticity.hpp"
#include "cdpr/dynamics/mass_matrix.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/motion/setpoint_generator.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct Case {
  const char* name;
  const char* robot;  // targets/robots/<name>.yaml, or "user:<file>" for tests/data/user_robots
  Vec6<double> from, to;
  double ea;  // N
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

Robot robot_of(const Case& c) {
  const std::string name = c.robot;
  if (name.rfind("user:", 0) != 0) return test::load_robot(name);
  const auto r = host::load_robot_file(test::source_path("tests/data/user_robots/" + name.substr(5)));
  EXPECT_TRUE(r) << r.error().message;
  return r ? r->robot : Robot{};
}

// Every setpoint of the dry run.
struct Recorder : SetpointObserver {
  std::vector<Setpoint> rows;
  Status observe(const Setpoint& s) override {
    rows.push_back(s);
    return Status::kOk;
  }
};

// The sample the dry run gives the filter at a setpoint (the generator's own elastic_sample, R and
// Ξ from the setpoint's pose).
ElasticSample sample_at(const Robot& robot, const CableElasticity& e, const Setpoint& s) {
  PoseKinematics<double> kin;
  EXPECT_EQ(compute_pose_kinematics(robot, s.pose, kin), Status::kOk);
  ElasticSample out;
  elastic_sample(robot, e, kin.R, kin.Xi, s.tensions, s, out);
  return out;
}

void expect_same_modes(const AxialModes& got, const AxialModes& want, const std::string& where) {
  ASSERT_EQ(got.n, want.n) << where;
  for (int j = 0; j < want.n; ++j) {
    EXPECT_NEAR(got.omega[j], want.omega[j], 1e-12 * want.omega[j]) << where << " mode " << j;
    EXPECT_NEAR(got.zeta[j], want.zeta[j], 1e-10 * want.zeta[j]) << where << " mode " << j;
    if (j > 0) EXPECT_LE(got.omega[j - 1], got.omega[j]) << where;
  }
}

class ElasticFilterModes : public ::testing::TestWithParam<Case> {};

TEST_P(ElasticFilterModes, AreEigensSolversAtEverySample) {
  const Case& c = GetParam();
  const Robot robot = robot_of(c);
  MoveRequest r;
  r.from = c.from;
  r.to = c.to;
  r.controlled = test::controlled(robot.n);
  r.hold_time = 0.6;
  r.elasticity = CableElasticity{c.ea, 0.05};
  r.min_tension = 0.0;  // the modes are the point here, not the move's acceptance
  Plan plan;
  PlanReport report;
  ASSERT_EQ(plan_move(robot, r, plan, report), Status::kOk) << c.name;
  Recorder dry;
  auto gen = std::make_unique<SetpointGenerator>();
  TensionPrediction p;
  const Status started = gen->check_and_arm(robot, plan, &p, &dry);
  ASSERT_TRUE(started == Status::kOk || started == Status::kSlackCable) << status_message(started);
  ASSERT_GT(dry.rows.size(), 1000u);

  ElasticTensionFilter filter;
  ASSERT_EQ(filter.reset(robot, plan.elasticity, sample_at(robot, plan.elasticity, dry.rows[0])), Status::kOk);
  for (size_t k = 1; k < dry.rows.size(); ++k) {
    const ElasticSample s = sample_at(robot, plan.elasticity, dry.rows[k]);
    VecN<double> tensions;
    ASSERT_EQ(filter.process(plan.control_period, s, tensions), Status::kOk) << c.name << " at " << k;
    AxialModes want;
    ASSERT_EQ(axial_modes(robot, plan.elasticity, s.R, s.Xi, s.commanded, want), Status::kOk);
    expect_same_modes(filter.modes(), want, std::string(c.name) + " at t = " + std::to_string(dry.rows[k].t));
    if (::testing::Test::HasFailure()) return;
  }

  // A sample far from the last: the pose at the move's middle, after its end.
  const ElasticSample far = sample_at(robot, plan.elasticity, dry.rows[dry.rows.size() / 2]);
  VecN<double> tensions;
  ASSERT_EQ(filter.process(plan.control_period, far, tensions), Status::kOk);
  AxialModes want;
  ASSERT_EQ(axial_modes(robot, plan.elasticity, far.R, far.Xi, far.commanded, want), Status::kOk);
  expect_same_modes(filter.modes(), want, std::string(c.name) + " after a jump");
}

// The closed form of Ξ M⁻¹ Ξᵀ (dynamics/mass_matrix.hpp) against M of eq. 25 factorised by Eigen's
// LDLT, at seeded random poses of the 4- and 5-cable robots.
template <int N>
void expect_inverse_mass(const Robot& robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> x(0.8, 1.6), y(-0.6, 0.2), z(-0.6, -0.3), angle(-0.4, 0.4);
  for (int k = 0; k < 50; ++k) {
    PoseKinematics<double> kin;
    ASSERT_EQ(
        compute_pose_kinematics(robot, test::pose(x(rng), y(rng), z(rng), angle(rng), angle(rng), angle(rng)), kin),
        Status::kOk);
    const Eigen::Matrix<double, N, 6> Xi = kin.Xi;
    const Eigen::Matrix<double, N, N> want = Xi * mass_matrix(robot, kin.R).ldlt().solve(Xi.transpose());
    const Eigen::Matrix<double, N, N> got = cable_inverse_mass<double, N>(robot, kin.R, Xi);
    EXPECT_LE((got - want).norm(), 1e-12 * want.norm()) << k;
  }
}

TEST(CableInverseMass, IsXiTimesTheInverseMassMatrixTimesXiT) {
  std::mt19937 rng(23);
  expect_inverse_mass<4>(test::load_robot("unibo-4cable"), rng);
  expect_inverse_mass<5>(test::load_robot("camrig-5cable"), rng);
}

const Vec6<double> kFrom = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kTo = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);

INSTANTIATE_TEST_SUITE_P(
    Robots, ElasticFilterModes,
    ::testing::Values(Case{"section6_ea1e5", "unibo-4cable", kFrom, kTo, 1e5},
                      Case{"section6_ea1e6", "unibo-4cable", kFrom, kTo, 1e6},
                      Case{"section6_ea1e7", "unibo-4cable", kFrom, kTo, 1e7},
                      Case{"three_cables", "unibo-3cable", test::pose(1.07, -0.85, -0.40, 0, 0, 0),
                           test::pose(1.22, -0.70, -0.32, 0, 0, 0), 1e5},
                      Case{"two_cables", "unibo-2cable", test::pose(0.83, -0.54, -0.67, 0, 0, 0),
                           test::pose(1.03, -0.54, -0.55, 0, 0, 0), 1e5},
                      Case{"five_cables", "camrig-5cable", test::pose(1.1, 0.825, 1.5, -0.626, 0.2, 0.2),
                           test::pose(1.2, 0.9, 1.45, -0.626, 0.2, 0.2), 1e5},
                      Case{"camrig", "user:user-4cable-camrig.yaml", test::pose(1.2, 1.0, 1.5, 0, 0, 0),
                           test::pose(2.8, 2.0, 1.2, 0, 0, 0), 1e6}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace cdpr
