// The internal dynamics (eq. 65-68) against independent routes, on seeded random states of the 2-,
// 3-, 4- and 5-cable robots (poses in each frame, rates and prescribed accelerations at random):
//   - both routes (ζ_d prescribed, lengths prescribed) satisfy the platform's Newton-Euler balance
//     written out here from its parts: m(p̈ + α × s + ω × (ω × s)) and I_P α + m s × p̈ + ω × (I_P ω)
//     against the external wrench minus the cables' Ξᵀτ, with I_P by the parallel-axis theorem and
//     α = H ε̈ + Ḣ ε̇ with Ḣ from a central difference of H;
//   - the two routes agree: the accelerations of the ζ_d-prescribed route, turned into the lengths'
//     second derivative l̈ = J ζ̈ + J̇ ζ̇ (J̇ by a central difference along ζ̇), given to the
//     lengths-prescribed route, return the same ζ̈ and the same tensions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "cdpr/dynamics/internal_dynamics.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/model/rotation.hpp"
#include "cdpr/statics/external_wrench.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct Case {
  const char* robot;
  double lo[3], hi[3];  // the box the random positions are drawn from (m)
};

struct State {
  Vec6<double> zeta, zeta_dot;
  VecN<double> zd_ddot;
};

class InternalDynamicsTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const std::string name = GetParam().robot;  // a prototype's name, or a path under tests/data/
    if (name.find('/') == std::string::npos) {
      robot = test::load_robot(name);
    } else {
      const auto r = host::load_robot_file(test::source_path("tests/data/" + name));
      ASSERT_TRUE(r) << r.error().message;
      robot = r->robot;
    }
    ASSERT_EQ(default_controlled_split(robot.n, split), Status::kOk);
  }
  // A state whose kinematics hold (every attachment outside its pulley).
  bool draw(std::mt19937& rng, State& s) const {
    const Case& c = GetParam();
    std::uniform_real_distribution<double> u(0.0, 1.0), e(-0.3, 0.3), v(-0.4, 0.4), a(-2.0, 2.0);
    for (int k = 0; k < 3; ++k) s.zeta[k] = c.lo[k] + (c.hi[k] - c.lo[k]) * u(rng);
    for (int k = 3; k < 6; ++k) s.zeta[k] = e(rng);
    for (int k = 0; k < 6; ++k) s.zeta_dot[k] = v(rng);
    s.zd_ddot.resize(robot.n);
    for (int k = 0; k < robot.n; ++k) s.zd_ddot[k] = a(rng);
    PoseKinematics<double> kin;
    return compute_pose_kinematics(robot, s.zeta, kin) == Status::kOk;
  }
  // ζ_d prescribed at s, with the tensions.
  Status prescribed(const State& s, PoseKinematics<double>& kin, DynamicsOutput& d) const {
    return internal_dynamics(robot, split, ControlledMotion::kPrescribed, s.zeta, s.zeta_dot, s.zd_ddot, true, kin, d);
  }
  Vec6<double> full_acceleration(const DynamicsOutput& out) const {
    Vec6<double> z;
    for (int k = 0; k < robot.n; ++k) z[split.dependent_at(k)] = out.controlled_acceleration[k];
    for (int j = 0; j < split.free_count(); ++j) z[split.free_at(j)] = out.free_acceleration[j];
    return z;
  }
  // |Newton-Euler residual| / |external wrench + cable wrench| at (ζ, ζ̇, ζ̈, τ).
  double balance_residual(const State& s, const Vec6<double>& zeta_ddot, const VecN<double>& tau) const {
    const Vec3<double> eps = s.zeta.tail<3>(), eps_dot = s.zeta_dot.tail<3>();
    const Mat3<double> R = rotation_matrix(robot.angles, eps), H = angular_velocity_map(robot.angles, eps);
    constexpr double h = 1e-6;
    const Mat3<double> H_dot = (angular_velocity_map(robot.angles, Vec3<double>(eps + h * eps_dot)) -
                                angular_velocity_map(robot.angles, Vec3<double>(eps - h * eps_dot))) /
                               (2.0 * h);
    const Vec3<double> omega = H * eps_dot;
    const Vec3<double> alpha = H * Vec3<double>(zeta_ddot.tail<3>()) + H_dot * eps_dot;
    const Vec3<double> p_ddot = zeta_ddot.head<3>();
    const double m = robot.mass;
    const Vec3<double> s_com = R * robot.com;
    const Mat3<double> I_P = R * robot.inertia_com * R.transpose() +
                             m * (s_com.squaredNorm() * Mat3<double>::Identity() - s_com * s_com.transpose());
    Vec6<double> inertial;
    inertial.head<3>() = m * (p_ddot + alpha.cross(s_com) + omega.cross(Vec3<double>(omega.cross(s_com))));
    inertial.tail<3>() = I_P * alpha + m * s_com.cross(p_ddot) + omega.cross(Vec3<double>(I_P * omega));
    PoseKinematics<double> kin;
    EXPECT_EQ(compute_pose_kinematics(robot, s.zeta, kin), Status::kOk);
    const Vec6<double> f = external_wrench(robot, R);
    const Vec6<double> cables = kin.Xi.transpose() * tau;
    return (inertial - (f - cables)).norm() / (f.norm() + cables.norm());
  }

  // f(trial, s, kin, d) for 200 seeded random states, d the dynamics with ζ_d prescribed there and
  // kin its kinematics.
  template <class F>
  void for_each_state(unsigned seed, F f) {
    std::mt19937 rng(seed);
    int checked = 0;
    for (int trial = 0; trial < 400 && checked < 200; ++trial) {
      State s;
      if (!draw(rng, s)) continue;
      PoseKinematics<double> kin;
      DynamicsOutput d;
      ASSERT_EQ(prescribed(s, kin, d), Status::kOk);
      f(trial, s, kin, d);
      if (HasFatalFailure()) return;
      ++checked;
    }
    EXPECT_EQ(checked, 200);
  }

  Robot robot;
  CoordinateSplit split;
};

TEST_P(InternalDynamicsTest, BothRoutesSatisfyTheNewtonEulerBalance) {
  for_each_state(23, [&](int trial, const State& s, PoseKinematics<double>& kin, const DynamicsOutput& d) {
    EXPECT_LT((d.controlled_acceleration - s.zd_ddot).norm(), 1e-15);  // as prescribed
    EXPECT_LT(balance_residual(s, full_acceleration(d), d.tensions), 1e-8) << "zeta_d prescribed, state " << trial;
    // The lengths held (l̈ = 0): a different ζ̈, the same balance.
    DynamicsOutput held;
    ASSERT_EQ(internal_dynamics(robot, split, ControlledMotion::kLengthsPrescribed, s.zeta, s.zeta_dot, VecN<double>(),
                                true, kin, held),
              Status::kOk);
    EXPECT_LT(balance_residual(s, full_acceleration(held), held.tensions), 1e-8) << "lengths held, state " << trial;
  });
}

TEST_P(InternalDynamicsTest, PrescribedCoordinatesAndPrescribedLengthsAgree) {
  for_each_state(29, [&](int trial, const State& s, PoseKinematics<double>& kin, const DynamicsOutput& d) {
    const Vec6<double> zeta_ddot = full_acceleration(d);
    // l̈ = J ζ̈ + J̇ ζ̇, J̇ = dJ/dt along ζ̇ by a central difference.
    constexpr double h = 1e-6;
    PoseKinematics<double> ahead, behind;
    ASSERT_EQ(compute_pose_kinematics(robot, Vec6<double>(s.zeta + h * s.zeta_dot), ahead), Status::kOk);
    ASSERT_EQ(compute_pose_kinematics(robot, Vec6<double>(s.zeta - h * s.zeta_dot), behind), Status::kOk);
    const VecN<double> l_ddot = kin.J * zeta_ddot + (ahead.J - behind.J) * s.zeta_dot / (2.0 * h);
    DynamicsOutput l;
    ASSERT_EQ(
        internal_dynamics(robot, split, ControlledMotion::kLengthsPrescribed, s.zeta, s.zeta_dot, l_ddot, true, kin, l),
        Status::kOk);
    const double scale = 1.0 + zeta_ddot.norm();
    EXPECT_LT((full_acceleration(l) - zeta_ddot).norm() / scale, 1e-6) << "state " << trial;
    EXPECT_LT((l.tensions - d.tensions).norm() / (1.0 + d.tensions.norm()), 1e-6) << "state " << trial;
  });
}

// Bad input changes nothing and says why.
TEST_P(InternalDynamicsTest, BadInputIsRefused) {
  std::mt19937 rng(31);
  State s;
  while (!draw(rng, s)) {
  }
  PoseKinematics<double> kin;
  DynamicsOutput d;
  EXPECT_EQ(
      internal_dynamics(robot, split, ControlledMotion::kPrescribed, s.zeta, s.zeta_dot, VecN<double>(), true, kin, d),
      Status::kInvalidArgument);  // ζ̈_d of the wrong size
  Vec6<double> bad = s.zeta_dot;
  bad[0] = std::nan("");
  EXPECT_EQ(internal_dynamics(robot, split, ControlledMotion::kPrescribed, s.zeta, bad, s.zd_ddot, true, kin, d),
            Status::kNotFinite);
  ASSERT_EQ(compute_pose_kinematics(robot, s.zeta, kin), Status::kOk);
  Mat6F<double> J_perp(6, 1), Xi_perp(6, 1);  // bases of the wrong width (λ = 6 − n columns)
  J_perp.setZero();
  Xi_perp.setZero();
  if (robot.n != 5) {
    EXPECT_EQ(internal_dynamics_at(robot, split, ControlledMotion::kLengthsPrescribed, s.zeta_dot, VecN<double>(), true,
                                   kin, J_perp, Xi_perp, d),
              Status::kInvalidArgument);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Robots, InternalDynamicsTest,
    ::testing::Values(Case{"unibo-2cable", {0.5, -0.8, -0.8}, {1.8, 0.4, -0.1}},
                      Case{"unibo-3cable", {0.5, -0.8, -0.8}, {1.8, 0.4, -0.1}},
                      Case{"unibo-4cable", {0.5, -0.8, -0.8}, {1.8, 0.4, -0.1}},
                      Case{"camrig-5cable", {1.0, 0.8, 1.0}, {3.0, 2.2, 2.2}},
                      Case{"user_robots/user-3cable-b.yaml", {-0.5, -0.5, 0.3}, {0.5, 0.5, 1.5}},
                      Case{"user_robots/user-5cable-camrig.yaml", {1.0, 0.8, 1.0}, {3.0, 2.2, 2.2}}),
    [](const auto& info) {
      std::string name = info.param.robot;
      name = name.substr(name.find_last_of('/') + 1);
      name = name.substr(0, name.find(".yaml"));
      for (char& ch : name)
        if (ch == '-' || ch == '.') ch = '_';
      return name;
    });

}  // namespace
}  // namespace cdpr
