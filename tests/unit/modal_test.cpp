// Natural frequencies (eq. 53-55): invariances, scaling laws, mode normalisation, the
// non-symmetric case, and a second route through a finite-difference stiffness.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/constraint_manifold.hpp"
#include "finite_difference.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct Case {
  const char* robot;
  Vec6<double> pose;
};

const Case kCases[] = {{"unibo-4cable", test::pose(1.08, -0.17, -0.10, 0, 0, 0.07)},
                       {"unibo-4cable", test::pose(0.36, -0.82, -0.37, 0, 0, 0.12)},
                       {"unibo-3cable", test::pose(1.07, -0.85, -0.40, 0, 0, 0)},
                       {"unibo-2cable", test::pose(0.83, -0.54, -0.67, 0, 0, 0)}};

class ModalTest : public ::testing::TestWithParam<Case> {
 protected:
  EquilibriumAnalysis analyse(const Robot& robot, const Vec6<double>& pose) {
    EquilibriumAnalysis a;
    EXPECT_EQ(analyse_at_controlled(robot, test::controlled(robot.n), pose, AnalysisOptions{}, a), Status::kOk);
    return a;
  }
};

TEST_P(ModalTest, PrototypeIsStableWithSixMinusNFrequencies) {
  const Robot robot = test::load_robot(GetParam().robot);
  const EquilibriumAnalysis a = analyse(robot, GetParam().pose);
  EXPECT_TRUE(a.modal.stable);
  EXPECT_TRUE(a.modal.symmetric);
  ASSERT_EQ(a.modal.lambda, 6 - robot.n);
  for (int j = 0; j < a.modal.lambda; ++j) {
    EXPECT_GT(a.modal.frequencies_hz[j], 0.2);
    EXPECT_LT(a.modal.frequencies_hz[j], 4.0);  // "no natural frequency above 4 Hz" (Section V-A)
    if (j > 0) {
      EXPECT_GE(a.modal.frequencies_hz[j], a.modal.frequencies_hz[j - 1]);
    }
  }
}

TEST_P(ModalTest, ModesAreMassNormalisedEigenvectors) {
  const Robot robot = test::load_robot(GetParam().robot);
  const EquilibriumAnalysis a = analyse(robot, GetParam().pose);
  const auto& M = a.free_motion.M_perp;
  const auto& K = a.free_motion.K_perp;
  const Eigen::MatrixXd G = a.modal.modes;
  EXPECT_LT((G.transpose() * M * G - Eigen::MatrixXd::Identity(a.modal.lambda, a.modal.lambda)).cwiseAbs().maxCoeff(),
            1e-10);
  for (int j = 0; j < a.modal.lambda; ++j) {
    const double w2 = a.modal.omega_squared[j];
    EXPECT_LT((K * G.col(j) - w2 * M * G.col(j)).norm(), 1e-9 * K.norm() * G.col(j).norm());
    EXPECT_NEAR(a.modal.frequencies_hz[j], std::sqrt(w2) / (2 * kPi), 1e-15);
  }
}

// The frequencies do not depend on which coordinates are called free (any valid P).
TEST_P(ModalTest, FrequenciesDoNotDependOnTheFreeCoordinates) {
  const Robot robot = test::load_robot(GetParam().robot);
  const EquilibriumAnalysis ref = analyse(robot, GetParam().pose);
  PoseKinematics<double> kin;
  ASSERT_EQ(compute_pose_kinematics(robot, ref.pose, kin), Status::kOk);
  int splits = 0;
  for (int mask = 0; mask < 64; ++mask) {
    int dep[6], count = 0;
    for (int i = 0; i < 6; ++i)
      if (mask & (1 << i)) dep[count++] = i;
    if (count != robot.n) continue;
    CoordinateSplit s;
    ASSERT_EQ(make_split(robot.n, dep, s), Status::kOk);
    AnalysisOptions options;
    options.choose_free_coordinates = false;
    options.free_coordinates = s;
    EquilibriumAnalysis a;
    const Status st = analyse_free_motion(robot, kin, ref.tensions, options, a);
    if (st == Status::kSingular) continue;  // this P has rank(D_d) < n here
    ASSERT_EQ(st, Status::kOk);
    for (int j = 0; j < a.modal.lambda; ++j)
      EXPECT_NEAR(a.modal.frequencies_hz[j], ref.modal.frequencies_hz[j], 1e-9 * ref.modal.frequencies_hz[j]);
    ++splits;
  }
  EXPECT_GE(splits, 5);
}

// ... nor on the angle parametrisation: the same physical pose described by ZYX angles.
TEST_P(ModalTest, FrequenciesDoNotDependOnTheAngleConvention) {
  const Robot robot = test::load_robot(GetParam().robot);
  const EquilibriumAnalysis ref = analyse(robot, GetParam().pose);
  Robot zyx = robot;
  zyx.angles = AngleConvention::kZyx;
  Vec6<double> pose = ref.pose;
  pose.tail<3>() = angles_from_rotation(AngleConvention::kZyx,
                                        rotation_matrix(AngleConvention::kXyz, Vec3<double>(ref.pose.tail<3>())));
  PoseKinematics<double> kin;
  ASSERT_EQ(compute_pose_kinematics(zyx, pose, kin), Status::kOk);
  EXPECT_LT((kin.lengths - ref.lengths).cwiseAbs().maxCoeff(), 1e-13);
  EquilibriumAnalysis a;
  ASSERT_EQ(analyse_free_motion(zyx, kin, ref.tensions, AnalysisOptions{}, a), Status::kOk);
  for (int j = 0; j < a.modal.lambda; ++j)
    EXPECT_NEAR(a.modal.frequencies_hz[j], ref.modal.frequencies_hz[j], 1e-9 * ref.modal.frequencies_hz[j]);
  // And the equilibrium solved in ZYX from the same lengths is the same pose.
  EquilibriumAnalysis solved;
  ASSERT_EQ(analyse_at_lengths(zyx, ref.lengths, pose, AnalysisOptions{}, solved), Status::kOk);
  EXPECT_LT((solved.pose - pose).cwiseAbs().maxCoeff(), 1e-10);
}

TEST_P(ModalTest, ScalingLaws) {
  const Robot robot = test::load_robot(GetParam().robot);
  const EquilibriumAnalysis ref = analyse(robot, GetParam().pose);
  // Mass, inertia and wrench scaled together: same equilibrium, same frequencies.
  Robot heavy = robot;
  heavy.mass *= 3.7;
  heavy.inertia_com *= 3.7;
  const EquilibriumAnalysis h = analyse(heavy, GetParam().pose);
  EXPECT_LT((h.pose - ref.pose).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((h.tensions - 3.7 * ref.tensions).norm(), 1e-8 * ref.tensions.norm());
  // Gravity × 4: same equilibrium, frequencies × 2.
  Robot strong = robot;
  strong.gravity *= 4.0;
  const EquilibriumAnalysis g = analyse(strong, GetParam().pose);
  EXPECT_LT((g.pose - ref.pose).cwiseAbs().maxCoeff(), 1e-10);
  for (int j = 0; j < ref.modal.lambda; ++j) {
    EXPECT_NEAR(h.modal.frequencies_hz[j], ref.modal.frequencies_hz[j], 1e-9 * ref.modal.frequencies_hz[j]);
    EXPECT_NEAR(g.modal.frequencies_hz[j], 2.0 * ref.modal.frequencies_hz[j], 1e-9 * ref.modal.frequencies_hz[j]);
  }
}

// Second route: K⊥ by finite differences of f⊥ along the manifold, eigenvalues of M⊥⁻¹K⊥ by a
// general solver.
TEST_P(ModalTest, FrequenciesFromFiniteDifferenceStiffness) {
  const Robot robot = test::load_robot(GetParam().robot);
  const EquilibriumAnalysis ref = analyse(robot, GetParam().pose);
  const CoordinateSplit& split = ref.free_motion.split;
  const int lambda = split.free_count();
  Eigen::VectorXd zf(lambda);
  for (int j = 0; j < lambda; ++j) zf[j] = ref.pose[split.free_at(j)];
  const Eigen::MatrixXd K = -test::central_difference(
      [&](const Eigen::VectorXd& f) {
        Vec6<double> z = ref.pose;
        for (int j = 0; j < lambda; ++j) z[split.free_at(j)] = f[j];
        PoseKinematics<double> k;
        EXPECT_EQ(solve_dependent_coordinates(robot, ref.lengths, split, z, k), Status::kOk);
        Mat6F<double> Jp, Xp;
        EXPECT_EQ(free_motion_basis(k, split, Jp, Xp), Status::kOk);
        return Eigen::VectorXd(Xp.transpose() * external_wrench(robot, k.R));
      },
      zf, 1e-4);
  const Eigen::MatrixXd M = ref.free_motion.M_perp;
  Eigen::VectorXd w2 = Eigen::EigenSolver<Eigen::MatrixXd>(M.inverse() * K).eigenvalues().real();
  std::sort(w2.data(), w2.data() + w2.size());
  for (int j = 0; j < lambda; ++j)
    EXPECT_NEAR(std::sqrt(w2[j]) / (2 * kPi), ref.modal.frequencies_hz[j], 1e-6 * ref.modal.frequencies_hz[j]);
}

INSTANTIATE_TEST_SUITE_P(Prototype, ModalTest, ::testing::ValuesIn(kCases));

// With a moment μ ≠ 0, K⊥₀ is not symmetric: the general eigen route must agree with M⊥⁻¹K⊥.
TEST(Modal, NonSymmetricStiffnessUsesTheGeneralSolver) {
  Robot robot = test::load_robot("unibo-4cable");
  robot.wrench.moment = Vec3<double>(0.8, -0.5, 0.6);
  EquilibriumAnalysis a;
  ASSERT_EQ(analyse_at_controlled(robot, test::controlled(4), test::pose(1.08, -0.17, -0.10, 0, 0, 0.07),
                                  AnalysisOptions{}, a),
            Status::kOk);
  EXPECT_FALSE(a.modal.symmetric);
  const Eigen::MatrixXd M = a.free_motion.M_perp, K = a.free_motion.K_perp;
  Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M.inverse() * K).eigenvalues();
  std::vector<double> re;
  for (int j = 0; j < ev.size(); ++j) re.push_back(ev[j].real());
  std::sort(re.begin(), re.end());
  for (int j = 0; j < a.modal.lambda; ++j) EXPECT_NEAR(a.modal.omega_squared[j], re[j], 1e-9 * std::abs(re[j]));
  EXPECT_TRUE(a.modal.stable);
  const Eigen::MatrixXd G = a.modal.modes;
  for (int j = 0; j < a.modal.lambda; ++j) {
    EXPECT_NEAR(G.col(j).dot(M * G.col(j)), 1.0, 1e-12);
    EXPECT_LT((K * G.col(j) - a.modal.omega_squared[j] * M * G.col(j)).norm(), 1e-8 * K.norm());
  }
}

TEST(Modal, NegativeStiffnessIsUnstable) {
  MatFF<double> M(2, 2), K(2, 2);
  M << 2.0, 0.1, 0.1, 1.0;
  K << -3.0, 0.2, 0.2, 5.0;
  ModalAnalysis m;
  ASSERT_EQ(modal_analysis(M, K, m), Status::kOk);
  EXPECT_FALSE(m.stable);
  EXPECT_EQ(m.frequencies_hz[0], 0.0);
  EXPECT_GT(m.frequencies_hz[1], 0.0);
}

TEST(Modal, BadMatricesAreRefused) {
  MatFF<double> M(2, 2), K(2, 2);
  M << 1.0, 0.0, 0.0, -1.0;  // not positive definite
  K << 1.0, 0.0, 0.0, 1.0;
  ModalAnalysis m;
  EXPECT_EQ(modal_analysis(M, K, m), Status::kSingular);
  M(1, 1) = 1.0;
  K(0, 1) = std::nan("");
  EXPECT_EQ(modal_analysis(M, K, m), Status::kNotFinite);
  MatFF<double> K3(3, 3);
  K3.setIdentity();
  EXPECT_EQ(modal_analysis(M, K3, m), Status::kInvalidArgument);
}

}  // namespace
}  // namespace cdpr
