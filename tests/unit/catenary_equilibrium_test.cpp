// Lengths → the platform's rest with heavy cables (statics/catenary_equilibrium.hpp), checked by the
// test's own route: at the pose found, each cable is integrated as a hanging elastic cable (RK4) from
// the exit point with the tension and direction found there and must arrive at its attachment; the
// exit point lies on the pulley with the cable tangent to it; the paid-out length is the free span
// plus the unstretched arc; the six equations of the platform's balance hold with the integrated end
// forces. The stadium's figures of issue 37; vanishing weight gives the massless model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cdpr/statics/cable_tensions.hpp"
#include "cdpr/statics/catenary_equilibrium.hpp"
#include "cdpr/statics/equilibrium.hpp"
#include "cdpr/statics/hanging_guess.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

// The stadium camera with its 0.05 kg/m, EA 2e6 N cables; `massless` drops the weight and stretch.
Robot stadium(bool massless = false) {
  const auto f = host::load_robot_file(test::source_path("tests/data/heavy_cables/stadium-4cable.yaml"));
  EXPECT_TRUE(f) << f.error().message;
  Robot r = f ? f->robot : Robot{};
  for (int i = 0; massless && i < r.n; ++i) r.cables[i].mass_per_length = r.cables[i].ea = 0.0;
  return r;
}

// The massless equilibrium of the same lengths: the first guess.
Vec6<double> massless_rest(const Robot& robot, const VecN<double>& lengths, VecN<double>* tensions = nullptr) {
  Vec6<double> guess;
  EXPECT_EQ(hanging_pose_guess(robot, lengths, guess), Status::kOk);
  Equilibrium<double> eq;
  PoseKinematics<double> kin;
  EXPECT_EQ(equilibrium_from_lengths(robot, lengths, guess, NewtonOptions{}, eq, kin), Status::kOk);
  if (tensions) *tensions = eq.tensions;
  return eq.pose;
}

// The test's own check of one cable at the pose: integrate from B, compare with A; the force it
// puts on the platform at A.
Vec3<double> check_cable(const Robot& robot, const CatenaryEquilibrium<double>& eq, int i, double length) {
  const Cable& c = robot.cables[i];
  const HeavyCable<double>& h = eq.cables[i];
  const Mat3<double> R = rotation_matrix(robot.angles, angle_trig(Vec3<double>(eq.pose.tail<3>())));
  const Vec3<double> A = eq.pose.head<3>() + R * c.attachment;
  const Vec3<double> B = h.pulley.b;
  const double g = robot.gravity.norm(), w = c.mass_per_length * g;
  const Vec3<double> up = -robot.gravity / g;
  // On the pulley and tangent to it: C = D + r u, u the horizontal (⊥ z) direction of B from the axis.
  const Vec3<double> DB = B - c.d;
  const Vec3<double> u = (DB - DB.dot(c.z) * c.z).normalized();
  const Vec3<double> C = c.d + c.radius * u;
  const Vec3<double> t = h.catenary.tangent_start;
  EXPECT_NEAR((B - C).norm(), c.radius, 1e-12) << i;
  EXPECT_NEAR((B - C).dot(t), 0.0, 1e-9 * c.radius) << i;
  EXPECT_NEAR(t.dot(c.z.cross(u)), 0.0, 1e-9) << i;  // in the pulley's plane
  // The wrapped arc from D (at −r u from C) round to B; unstretched under T_B.
  const Vec3<double> n = (B - C) / c.radius;
  const double psi = std::atan2(n.dot(c.z), n.dot(u));
  const double TB = eq.tensions_pulley[i];
  const double free = length - c.radius * (kPi - psi) / (1 + TB / c.ea);
  // The span: dT/ds = w up along the unstretched length, dx/ds = T/|T| (1 + |T|/EA); RK4.
  Vec3<double> x = B;
  const int steps = 4000;
  const double ds = free / steps;
  auto rate = [&](double s) {
    const Vec3<double> T = TB * t + w * s * up;
    return Vec3<double>(T / T.norm() * (1 + T.norm() / c.ea));
  };
  for (int k = 0; k < steps; ++k) {
    const double s = k * ds;
    x += ds / 6 * (rate(s) + 4 * rate(s + ds / 2) + rate(s + ds));
  }
  EXPECT_LT((x - A).norm(), 1e-8 * length) << i << ": " << (x - A).transpose();
  const Vec3<double> T_end = TB * t + w * free * up;
  EXPECT_NEAR(T_end.norm(), eq.tensions[i], 1e-9 * TB) << i;
  return -T_end;
}

// The six equations of the platform's balance with the test's own end forces.
void check_balance(const Robot& robot, const CatenaryEquilibrium<double>& eq, const VecN<double>& lengths) {
  const Mat3<double> R = rotation_matrix(robot.angles, angle_trig(Vec3<double>(eq.pose.tail<3>())));
  Vec3<double> force = robot.mass * robot.gravity, moment = (R * robot.com).cross(robot.mass * robot.gravity);
  for (int i = 0; i < robot.n; ++i) {
    const Vec3<double> F = check_cable(robot, eq, i, lengths[i]);
    force += F;
    moment += (R * robot.cables[i].attachment).cross(F);
  }
  const double W = robot.mass * robot.gravity.norm();
  EXPECT_LT(force.norm(), 1e-8 * W) << force.transpose();
  EXPECT_LT(moment.norm(), 1e-8 * W) << moment.transpose();
}

// Issue 37's figures are for point pulleys at D (the paid-out length ‖A − D‖ when straight): here
// with the radius at its 0.1 mm bound. Then with the file's 0.2 m pulleys (the arc takes 0.4 m).
TEST(CatenaryEquilibrium, TheStadiumAtTheFieldsCentreAsIssue37Measured) {
  const VecN<double> lengths = VecN<double>::Constant(4, 60.5);
  for (const double radius : {1e-4, 0.2}) {
    Robot robot = stadium(), massless = stadium(true);
    for (int i = 0; i < robot.n; ++i) {
      robot.cables[i].radius = massless.cables[i].radius = radius;
      if (radius < 1e-3) robot.cables[i].mass_per_length = 0.49 / 9.81;  // the issue's 0.49 N/m
    }
    VecN<double> massless_tensions;
    const Vec6<double> guess = massless_rest(massless, lengths, &massless_tensions);
    CatenaryEquilibrium<double> eq;
    ASSERT_EQ(catenary_equilibrium_from_lengths(robot, lengths, guess, NewtonOptions{}, eq), Status::kOk);
    std::printf(
        "stadium at 60.5 m, pulleys of %g m: z %.4f m (massless %.4f), T_A %.2f N, T_B %.2f N (massless "
        "%.2f), %d Newton iterations, %d tangent passes\n",
        radius, eq.pose[2], guess[2], eq.tensions[0], eq.tensions_pulley[0], massless_tensions[0], eq.report.iterations,
        eq.cables[0].passes);
    if (radius < 1e-3) {
      EXPECT_NEAR(guess[2], 12.448, 5e-4);  // the massless model's (issue 37)
      EXPECT_NEAR(massless_tensions[0], 152.2, 0.05);
      EXPECT_NEAR(eq.pose[2], 12.594, 1e-3);  // 12.5948 (the issue rounds its own point-pulley model)
      EXPECT_NEAR(eq.tensions[0], 200.7, 0.05);
      EXPECT_NEAR(eq.tensions_pulley[0], 209.3, 0.05);
    }
    EXPECT_NEAR(eq.pose[0], 0.0, 1e-9);
    EXPECT_NEAR(eq.pose[1], 0.0, 1e-9);
    EXPECT_LE(eq.report.iterations, 10);
    check_balance(robot, eq, lengths);
  }
}

TEST(CatenaryEquilibrium, HoldsItsEquationsOverTheField) {
  const Robot robot = stadium();
  const Robot massless = stadium(true);
  for (const Vec3<double> p : {Vec3<double>(0, 0, 12), Vec3<double>(-35, 0, 12), Vec3<double>(35, 10, 15),
                               Vec3<double>(20, -20, 6), Vec3<double>(0, 0, 20)}) {
    // The massless model's rest with x y z e3 held there, and its lengths: the field's usual poses.
    Equilibrium<double> rest;
    PoseKinematics<double> kin;
    ASSERT_EQ(equilibrium_from_controlled(massless, test::controlled(4), test::pose(p[0], p[1], p[2], 0, 0, 0),
                                          NewtonOptions{}, rest, kin),
              Status::kOk)
        << p.transpose();
    const VecN<double> lengths = kin.lengths, tau0 = rest.tensions;
    const Vec6<double> guess = rest.pose;
    CatenaryEquilibrium<double> eq;
    ASSERT_EQ(catenary_equilibrium_from_lengths(robot, lengths, guess, NewtonOptions{}, eq), Status::kOk) << p;
    check_balance(robot, eq, lengths);
    std::printf("(%g, %g, %g): massless pose off by %.3f m, %.4f rad; tensions off by up to %.1f %% (%d iterations)\n",
                p[0], p[1], p[2], (guess.head<3>() - eq.pose.head<3>()).norm(),
                (guess.tail<3>() - eq.pose.tail<3>()).norm(),
                100 * ((tau0 - eq.tensions).cwiseAbs().cwiseQuotient(eq.tensions)).maxCoeff(), eq.report.iterations);
  }
}

// Weightless elastic cables are straight springs: at the pose found, the massless model's rest
// tensions are the catenary's, and its (rigid) lengths are the paid-out ones stretched by T l/EA.
TEST(CatenaryEquilibrium, VanishingWeightIsTheMasslessModel) {
  const Robot massless = test::load_robot("unibo-4cable");
  Robot robot = massless;
  const double ea = 1e6;
  for (int i = 0; i < robot.n; ++i) {
    robot.cables[i].mass_per_length = 1e-9;
    robot.cables[i].ea = ea;
  }
  const Vec6<double> pose = test::pose(0.36, -0.82, -0.37, 0, 0, 0.12);
  Equilibrium<double> rigid;
  PoseKinematics<double> kin;
  ASSERT_EQ(equilibrium_from_controlled(massless, test::controlled(4), pose, NewtonOptions{}, rigid, kin), Status::kOk);
  const VecN<double> lengths = kin.lengths;
  // From the rigid pose 1 µm lower: there the cables already pull (at the rigid pose itself they are
  // just slack, and a weightless slack cable's shape is undetermined).
  const Vec6<double> guess = rigid.pose - test::pose(0, 0, 1e-6, 0, 0, 0);
  CatenaryEquilibrium<double> eq;
  ASSERT_EQ(catenary_equilibrium_from_lengths(robot, lengths, guess, NewtonOptions{}, eq), Status::kOk)
      << eq.report.iterations << " iterations, residual " << eq.report.residual;
  PoseKinematics<double> at;
  ASSERT_EQ(compute_pose_kinematics(massless, eq.pose, at), Status::kOk);
  VecN<double> tau;
  ASSERT_EQ(rest_tensions(massless, at, tau), Status::kOk);
  EXPECT_LT((tau - eq.tensions).norm(), 1e-7 * tau.norm()) << tau.transpose() << "\n" << eq.tensions.transpose();
  EXPECT_LT((eq.tensions_pulley - eq.tensions).norm(), 1e-6);
  for (int i = 0; i < robot.n; ++i) EXPECT_NEAR(at.lengths[i], lengths[i] * (1 + eq.tensions[i] / ea), 1e-9) << i;
  EXPECT_LT((eq.pose - rigid.pose).norm(), 1e-3);  // the stretch (≈ 5e-5 m) moves it a little
}

TEST(CatenaryEquilibrium, RefusesCablesWithNeitherWeightNorStretch) {
  const Robot massless = test::load_robot("unibo-4cable");
  CatenaryEquilibrium<double> eq;
  const VecN<double> lengths = VecN<double>::Constant(4, 1.0);
  EXPECT_EQ(
      catenary_equilibrium_from_lengths(massless, lengths, Vec6<double>(Vec6<double>::Zero()), NewtonOptions{}, eq),
      Status::kInvalidArgument);
}

}  // namespace
}  // namespace cdpr
