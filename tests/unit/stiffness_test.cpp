// Free-motion stiffness: T_i (eq. 34), K and Q (eq. 37, 39) and K⊥₀ (eq. 51) against finite
// differences of the projected wrench f⊥ = Ξ⊥ᵀ f along the constraint manifold at fixed lengths.
#include <gtest/gtest.h>

#include "cdpr/dynamics/free_motion.hpp"
#include "cdpr/kinematics/constraint_manifold.hpp"
#include "cdpr/statics/equilibrium.hpp"
#include "finite_difference.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

TEST(Stiffness, CableDirectionDerivativeMatchesEq34) {
  const Robot robot = test::load_robot("unibo-4cable");
  const Vec6<double> zeta = test::pose(1.2, -0.3, -0.4, 0.2, -0.1, 0.3);
  PoseKinematics<double> kin;
  ASSERT_EQ(compute_pose_kinematics(robot, zeta, kin), Status::kOk);
  for (int i = 0; i < robot.n; ++i) {
    const CableGeometry<double>& c = kin.cables[i];
    const Mat3<double> T = tangent_rate_matrix(c);
    Eigen::Matrix<double, 3, 6> analytic;
    analytic << T, -T * skew(c.a_prime);
    analytic = analytic * twist_map(kin.H);
    const Eigen::MatrixXd fd = test::central_difference(
        [&](const Vec6<double>& z) {
          PoseKinematics<double> k;
          EXPECT_EQ(compute_pose_kinematics(robot, z, k), Status::kOk);
          return Eigen::VectorXd(k.cables[i].t);
        },
        zeta);
    EXPECT_LT(test::relative_error(analytic, fd), 1e-7) << "cable " << i;
  }
}

struct Loaded {
  Robot robot;
  Equilibrium<double> eq;
  PoseKinematics<double> kin;
  CoordinateSplit split;
};

Loaded at_equilibrium(const char* name, const Vec3<double>& force, const Vec3<double>& point,
                      const Vec3<double>& moment, const Vec6<double>& pose) {
  Loaded s;
  s.robot = test::load_robot(name);
  s.robot.wrench.force = force;
  s.robot.wrench.point = point;
  s.robot.wrench.moment = moment;
  CoordinateSplit controlled;
  EXPECT_EQ(default_controlled_split(s.robot.n, controlled), Status::kOk);
  EXPECT_EQ(equilibrium_from_controlled(s.robot, controlled, pose, NewtonOptions{}, s.eq, s.kin), Status::kOk);
  EXPECT_EQ(choose_split(s.kin.J, s.split), Status::kOk);
  return s;
}

// −∂(Ξ⊥ᵀ f)/∂ζ_f with ζ moving on l(ζ) = l₀ and P fixed.
Eigen::MatrixXd projected_wrench_stiffness_fd(const Loaded& s) {
  const VecN<double> l0 = s.kin.lengths;
  const int lambda = s.split.free_count();
  Eigen::VectorXd zf(lambda);
  for (int j = 0; j < lambda; ++j) zf[j] = s.eq.pose[s.split.free_at(j)];
  return -test::central_difference(
      [&](const Eigen::VectorXd& f) {
        Vec6<double> z = s.eq.pose;
        for (int j = 0; j < lambda; ++j) z[s.split.free_at(j)] = f[j];
        PoseKinematics<double> k;
        EXPECT_EQ(solve_dependent_coordinates(s.robot, l0, s.split, z, k), Status::kOk);
        Mat6F<double> J_perp, Xi_perp;
        EXPECT_EQ(free_motion_basis(k, s.split, J_perp, Xi_perp), Status::kOk);
        return Eigen::VectorXd(Xi_perp.transpose() * external_wrench(s.robot, k.R));
      },
      zf, 1e-4);
}

struct WrenchCase {
  const char* name;
  const char* robot;
  Vec3<double> force, point, moment;
  Vec6<double> pose;
  bool symmetric;
};

class FreeMotionStiffness : public ::testing::TestWithParam<WrenchCase> {};

TEST_P(FreeMotionStiffness, MatchesFiniteDifferencesOfTheProjectedWrench) {
  const WrenchCase& c = GetParam();
  const Loaded s = at_equilibrium(c.robot, c.force, c.point, c.moment, c.pose);
  FreeMotion<double> fm;
  ASSERT_EQ(free_motion_matrices(s.robot, s.kin, s.eq.tensions, s.split, fm), Status::kOk);
  const Eigen::MatrixXd fd = projected_wrench_stiffness_fd(s);
  const double err = test::relative_error(Eigen::MatrixXd(fm.K_perp), fd);
  EXPECT_LT(err, 1e-6);
  const double asym = (fm.K_perp - fm.K_perp.transpose()).cwiseAbs().maxCoeff() / fm.K_perp.cwiseAbs().maxCoeff();
  if (c.symmetric) {
    EXPECT_LT(asym, 1e-12);
  } else {
    EXPECT_GT(asym, 1e-4);
  }

  // The printed eq. (41) (−τ t̃ã′ and +φ̃q̃′) must not be what passes.
  Mat6<double> printed = geometric_stiffness(s.kin, s.eq.tensions);
  for (int i = 0; i < s.robot.n; ++i)
    printed.bottomRightCorner<3, 3>() -=
        2.0 * s.eq.tensions[i] * skew(s.kin.cables[i].t) * skew(s.kin.cables[i].a_prime);
  printed.bottomRightCorner<3, 3>() -= load_stiffness_block(s.robot, s.kin.R);
  const Eigen::MatrixXd K_printed = fm.Xi_perp.transpose() * printed * fm.Xi_perp;
  EXPECT_GT(test::relative_error(K_printed, fd), 1e-2);
}

INSTANTIATE_TEST_SUITE_P(
    Wrenches, FreeMotionStiffness,
    ::testing::Values(WrenchCase{"gravity4", "unibo-4cable", Vec3<double>::Zero(), Vec3<double>::Zero(),
                                 Vec3<double>::Zero(), test::pose(1.08, -0.17, -0.10, 0, 0, 0.07), true},
                      WrenchCase{"gravity3", "unibo-3cable", Vec3<double>::Zero(), Vec3<double>::Zero(),
                                 Vec3<double>::Zero(), test::pose(1.07, -0.85, -0.40, 0, 0, 0), true},
                      WrenchCase{"gravity2", "unibo-2cable", Vec3<double>::Zero(), Vec3<double>::Zero(),
                                 Vec3<double>::Zero(), test::pose(0.83, -0.54, -0.67, 0, 0, 0), true},
                      WrenchCase{"force_at_point4", "unibo-4cable", Vec3<double>(4.0, -3.0, -10.0),
                                 Vec3<double>(0.1, -0.05, 0.3), Vec3<double>::Zero(),
                                 test::pose(1.08, -0.17, -0.10, 0, 0, 0.07), true},
                      WrenchCase{"moment4", "unibo-4cable", Vec3<double>(2.0, 1.0, -5.0), Vec3<double>(0.0, 0.1, 0.1),
                                 Vec3<double>(0.8, -0.5, 0.6), test::pose(1.08, -0.17, -0.10, 0, 0, 0.07), false},
                      WrenchCase{"moment3", "unibo-3cable", Vec3<double>::Zero(), Vec3<double>::Zero(),
                                 Vec3<double>(-0.6, 0.9, 0.3), test::pose(1.07, -0.85, -0.40, 0, 0, 0), false}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace cdpr
