// The tension change of each natural mode (mode_tensions.hpp, the model's side of pairing modes by
// their shapes) against an independent route: the elastic plant released along that mode at held
// lengths, its cable tensions' oscillation at the mode's frequency fitted by least squares, on the
// 4-, 3- and 2-cable prototypes. Stiff cables (EA 1e7 N), whose axial ringing is damped, so that the
// plant's slow motion is the rigid model's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <Eigen/QR>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/calibration/mode_tensions.hpp"
#include "cdpr/host/sim/plant.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct Case {
  const char* robot;
  Vec6<double> pose;
};
const Case kCases[] = {
    {"unibo-4cable", test::pose(1.08, -0.17, -0.10, 0, 0, 0.07)},
    {"unibo-3cable", test::pose(1.07, -0.85, -0.40, 0, 0, 0)},
    {"unibo-2cable", test::pose(0.83, -0.54, -0.67, 0, 0, 0)},
};

TEST(ModeTensions, ArePlantsTensionsInAFreeOscillationAlongEachMode) {
  for (const Case& c : kCases) {
    const Robot robot = test::load_robot(c.robot);
    EquilibriumAnalysis eq;
    ASSERT_EQ(analyse_at_controlled(robot, test::controlled(robot.n), c.pose, AnalysisOptions{}, eq), Status::kOk);
    Eigen::MatrixXd shapes;
    ASSERT_EQ(host::mode_tension_shapes(robot, eq, shapes), Status::kOk);
    ASSERT_EQ(shapes.rows(), robot.n);
    ASSERT_EQ(shapes.cols(), eq.modal.lambda);
    host::PlantSettings s;
    s.ea = 1e7;
    s.cable_damping = 0.3;  // the axial modes (hundreds of Hz) die out; the pendulum modes are untouched
    s.linear_damping = 0.0;
    s.angular_damping = 0.0;
    for (int mode = 0; mode < eq.modal.lambda; ++mode) {
      host::Plant plant;
      const host::Error init_error = plant.init(robot, s, 1e-3, eq.lengths, eq.pose);
      ASSERT_FALSE(init_error) << init_error.message;
      const Vec6<double> rest = plant.pose();
      const VecN<double> t0 = plant.tensions();
      const VecF<double> gamma = eq.modal.modes.col(mode);
      // Small: a pendulum mode changes the tensions at first order only a little (the 2-cable robot's
      // two slowest by 5e-4 N per mm), and its second-order change (at 2f) is not in the model.
      const double a = 1e-4 / gamma.head(eq.modal.lambda).cwiseAbs().maxCoeff();
      plant.set_state(
          Vec6<double>(rest + eq.free_motion.J_perp.leftCols(eq.modal.lambda) * gamma.head(eq.modal.lambda) * a),
          Vec6<double>::Zero());
      const double w = 2.0 * M_PI * eq.modal.frequencies_hz[mode], h = plant.step_size();
      const int steps = static_cast<int>(6.0 * 2.0 * M_PI / w / h);
      Eigen::MatrixXd basis(steps, 3), y(steps, robot.n);
      for (int k = 0; k < steps; ++k) {
        ASSERT_EQ(plant.integrate(eq.lengths.data(), h), Status::kOk);
        const double t = (k + 1) * h;
        basis.row(k) << 1.0, std::cos(w * t), std::sin(w * t);
        y.row(k) = (plant.tensions() - t0).head(robot.n).transpose();
      }
      const Eigen::MatrixXd coef = basis.colPivHouseholderQr().solve(y);  // 3 × n
      const Eigen::VectorXd measured = coef.row(1).transpose();           // released at rest: the cosine
      const Eigen::VectorXd model = a * shapes.col(mode);
      const double error = (measured - model).norm() / model.norm();
      std::printf("%s mode %d (%.3f Hz): model dT", c.robot, mode + 1, eq.modal.frequencies_hz[mode]);
      for (int i = 0; i < robot.n; ++i) std::printf(" %+.6f", model[i]);
      std::printf(" N, plant");
      for (int i = 0; i < robot.n; ++i) std::printf(" %+.6f", measured[i]);
      std::printf(" N (relative error %.2g)\n", error);
      EXPECT_LT(error, 0.03) << c.robot << " mode " << mode + 1;
    }
  }
}

}  // namespace
}  // namespace cdpr
