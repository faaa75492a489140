// The elastic plant against the model: RK4's energy drift shrinks 16× when h is halved; its rest
// tends to the model's static equilibrium as the cables stiffen (O(1/k)); its linearisation's slow
// eigenvalues are the model's natural frequencies for stiff cables; a free oscillation at held
// lengths rings at them (error per mode reported for the 4-, 3- and 2-cable robots).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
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

// The rigid model's equilibrium (controlled coordinates held) and its lengths.
EquilibriumAnalysis rigid(const Robot& robot, const Vec6<double>& pose) {
  EquilibriumAnalysis eq;
  EXPECT_EQ(analyse_at_controlled(robot, test::controlled(robot.n), pose, AnalysisOptions{}, eq), Status::kOk);
  return eq;
}

host::PlantSettings undamped(double ea) {
  host::PlantSettings s;
  s.ea = ea;
  s.cable_damping = 0.0;
  s.linear_damping = 0.0;
  s.angular_damping = 0.0;
  return s;
}

// RK4's order on the plant: the state error at a fixed time shrinks 16× when h is halved (O(h⁴));
// the energy drift of an undamped swing shrinks faster, 32× (RK4 errs on an oscillation's amplitude
// by (hω)⁶/144 per step: h⁵ over a fixed time).
TEST(Plant, RungeKuttaOrderOnTheStateAndTheEnergy) {
  const Robot robot = test::load_robot("unibo-4cable");
  const EquilibriumAnalysis eq = rigid(robot, kCases[0].pose);
  Vec6<double> kick;
  kick << 0.05, -0.03, 0.0, 0.4, -0.3, 0.2;  // a swing with all six motions in it
  double h0 = 0.0;
  auto run = [&](double h, double duration, Vec6<double>& pose_out, double& drift) {
    host::Plant plant;
    const host::Error init_error = plant.init(robot, undamped(1e5), 1e-3, eq.lengths, eq.pose);
    EXPECT_FALSE(init_error) << init_error.message;
    if (h0 == 0.0) h0 = plant.step_size();
    plant.set_state(plant.pose(), kick);
    plant.integrate(eq.lengths.data(), 0.0);  // outputs at the new state
    const double e0 = plant.energy(eq.lengths.data());
    const int steps = h > 0.0 ? static_cast<int>(std::round(duration / h)) : 0;
    for (int s = 0; s < steps; ++s) EXPECT_EQ(plant.integrate(eq.lengths.data(), h), Status::kOk);
    pose_out = plant.pose();
    drift = std::fabs(plant.energy(eq.lengths.data()) - e0);
  };
  Vec6<double> p1, p2, ref;
  double d1, d2, dref;
  run(0.0, 0.0, p1, d1);  // sets h0
  const double h = h0;
  run(h, 1.0, p1, d1);
  run(h / 2, 1.0, p2, d2);
  run(h / 16, 1.0, ref, dref);
  const double state_ratio = (p1 - ref).norm() / (p2 - ref).norm();
  run(h, 10.0, p1, d1);
  run(h / 2, 10.0, p2, d2);
  const double energy_ratio = d1 / d2;
  std::printf(
      "RK4 on the plant (EA 1e5 N, h = %.3g ms): state error ratio h : h/2 at 1 s = %.1f (16); "
      "energy drift over 10 s %.2e J -> %.2e J, ratio %.1f (32)\n",
      h * 1e3, state_ratio, d1, d2, energy_ratio);
  EXPECT_NEAR(state_ratio, 16.0, 3.0);
  EXPECT_NEAR(energy_ratio, 32.0, 6.0);
  EXPECT_LT(d1, 1e-3 * 0.5 * 8.0 * 0.05 * 0.05 * 10);  // small against the swing's energy
}

TEST(Plant, RestTendsToTheModelsEquilibriumAsTheCablesStiffen) {
  for (const Case& c : kCases) {
    const Robot robot = test::load_robot(c.robot);
    const EquilibriumAnalysis eq = rigid(robot, c.pose);
    double previous = 0.0;
    for (double ea : {1e5, 1e6, 1e7}) {
      host::Plant plant;
      const host::Error init_error = plant.init(robot, host::PlantSettings{ea}, 1e-3, eq.lengths, eq.pose);
      ASSERT_FALSE(init_error) << init_error.message;
      const Vec6<double> d = plant.pose() - eq.pose;
      const double err = d.norm();
      // The elastic rest carries the rigid tensions (within O(1/k)).
      for (int i = 0; i < robot.n; ++i)
        EXPECT_NEAR(plant.tensions()[i], eq.tensions[i], 2e4 / ea * eq.tensions[i]) << c.robot;
      if (previous > 0.0) {
        std::printf("%s: EA %.0e N, rest %.3e from the rigid equilibrium, ratio to EA/10: %.2f (O(1/k): 10)\n", c.robot,
                    ea, err, previous / err);
        EXPECT_NEAR(previous / err, 10.0, 1.0) << c.robot;
      }
      previous = err;
    }
  }
}

TEST(Plant, DampedItSettlesAtItsRest) {
  const Robot robot = test::load_robot("unibo-4cable");
  const EquilibriumAnalysis eq = rigid(robot, kCases[0].pose);
  host::PlantSettings s;
  s.linear_damping = 40.0;
  s.angular_damping = 1.0;
  host::Plant plant;
  const host::Error init_error = plant.init(robot, s, 1e-3, eq.lengths, eq.pose);
  ASSERT_FALSE(init_error) << init_error.message;
  const Vec6<double> rest = plant.pose();
  Vec6<double> away = rest;
  away[3] += 0.05;  // 3° about x
  plant.set_state(away, Vec6<double>::Zero());
  for (int k = 0; k < 20000; ++k) ASSERT_EQ(plant.integrate(eq.lengths.data(), plant.step_size()), Status::kOk);
  EXPECT_LT((plant.pose() - rest).norm(), 1e-6);
  EXPECT_LT(plant.twist().norm(), 1e-6);
}

// The slow eigenvalues of the linearised plant are the model's modes (rigid cables), within 0.1 %
// once k ≥ 1e6 N/m; the others are the cables' axial modes.
TEST(Plant, SlowEigenvaluesOfTheLinearisedPlantAreTheModelsFrequencies) {
  for (const Case& c : kCases) {
    const Robot robot = test::load_robot(c.robot);
    const EquilibriumAnalysis eq = rigid(robot, c.pose);
    for (double ea : {1e5, 1e7}) {
      host::Plant plant;
      const host::Error init_error = plant.init(robot, undamped(ea), 1e-3, eq.lengths, eq.pose);
      ASSERT_FALSE(init_error) << init_error.message;
      const Eigen::EigenSolver<Eigen::MatrixXd> eig(plant.linearised(eq.lengths.data()), false);
      std::vector<double> f;
      for (int k = 0; k < 12; ++k)
        if (eig.eigenvalues()[k].imag() > 0) f.push_back(eig.eigenvalues()[k].imag() / (2 * kPi));
      std::sort(f.begin(), f.end());
      ASSERT_EQ(static_cast<int>(f.size()), 6) << c.robot;
      const int lambda = eq.modal.lambda;
      double worst = 0.0;
      for (int j = 0; j < lambda; ++j) worst = std::fmax(worst, std::fabs(f[j] / eq.modal.frequencies_hz[j] - 1.0));
      const double k_min = ea / eq.lengths.maxCoeff();
      std::printf("%s: EA %.0e N (k >= %.1e N/m): slow modes within %.4f %% of the model; cable modes from %.1f Hz\n",
                  c.robot, ea, k_min, 100 * worst, f[lambda]);
      if (k_min >= 1e6) EXPECT_LT(worst, 1e-3) << c.robot;
      EXPECT_GT(f[lambda], f[lambda - 1]) << c.robot;  // the cables' modes lie above (not far: 8.6 Hz at 1e5 N)
    }
  }
}

// Displaced along each mode at held lengths and released, the plant oscillates at the model's
// frequency (measured from the zero crossings of that modal coordinate over 12 periods).
TEST(Plant, AFreeOscillationAtHeldLengthsRingsAtTheModelsFrequencies) {
  for (const Case& c : kCases) {
    const Robot robot = test::load_robot(c.robot);
    AnalysisOptions options;
    options.choose_free_coordinates = false;
    options.free_coordinates = test::controlled(robot.n);
    EquilibriumAnalysis eq;
    ASSERT_EQ(analyse_at_controlled(robot, options.free_coordinates, c.pose, options, eq), Status::kOk);
    const CoordinateSplit& split = options.free_coordinates;
    for (double ea : {1e5, 1e7}) {
      for (int mode = 0; mode < eq.modal.lambda; ++mode) {
        host::Plant plant;
        const host::Error init_error = plant.init(robot, undamped(ea), 1e-3, eq.lengths, eq.pose);
        ASSERT_FALSE(init_error) << init_error.message;
        const Vec6<double> rest = plant.pose();
        const VecF<double> gamma = eq.modal.modes.col(mode);
        const double amplitude = 2e-3 / gamma.cwiseAbs().maxCoeff();  // small: the linear regime
        // Along the mode on the constraint manifold's tangent: ζ = rest + J⊥ γ a.
        plant.set_state(Vec6<double>(rest + eq.free_motion.J_perp * gamma * amplitude), Vec6<double>::Zero());
        const VecF<double> weight = eq.free_motion.M_perp * gamma;
        const double f = eq.modal.frequencies_hz[mode];
        const double h = plant.step_size();
        const int steps = static_cast<int>(12.0 / f / h);
        double previous = 0.0, first = -1.0, last = -1.0;
        int crossings = 0;
        for (int k = 1; k <= steps; ++k) {
          ASSERT_EQ(plant.integrate(eq.lengths.data(), h), Status::kOk);
          const Vec6<double> p = plant.pose();
          double y = 0.0;
          for (int j = 0; j < eq.modal.lambda; ++j) y += weight[j] * (p[split.free_at(j)] - rest[split.free_at(j)]);
          if (k > 1 && previous * y < 0.0) {
            const double tc = (k - 1) * h + h * previous / (previous - y);
            if (first < 0) first = tc;
            last = tc;
            ++crossings;
          }
          previous = y;
        }
        ASSERT_GT(crossings, 10) << c.robot << " mode " << mode;
        const double measured = 0.5 * (crossings - 1) / (last - first);
        const double error_pct = 100.0 * (measured / f - 1.0);
        std::printf("%s mode %d, EA %.0e N: model %.4f Hz, plant %.4f Hz (%+.3f %%)\n", c.robot, mode + 1, ea, f,
                    measured, error_pct);
        EXPECT_LT(std::fabs(error_pct), ea >= 1e7 ? 0.1 : 3.0) << c.robot << " mode " << mode;
      }
    }
  }
}

TEST(Plant, BadSettingsAreRefusedByName) {
  const Robot robot = test::load_robot("unibo-4cable");
  const EquilibriumAnalysis eq = rigid(robot, kCases[0].pose);
  host::Plant plant;
  host::PlantSettings s;
  s.ea = -1.0;
  host::Error e = plant.init(robot, s, 1e-3, eq.lengths, eq.pose);
  EXPECT_EQ(e.status, Status::kInvalidArgument);
  EXPECT_NE(e.message.find("ea"), std::string::npos) << e.message;
  s = host::PlantSettings{};
  s.cable_damping = 1.5;
  e = plant.init(robot, s, 1e-3, eq.lengths, eq.pose);
  EXPECT_EQ(e.status, Status::kInvalidArgument);
  EXPECT_NE(e.message.find("cable_damping"), std::string::npos) << e.message;
  s = host::PlantSettings{};
  VecN<double> short_lengths = eq.lengths;
  short_lengths[0] = -1.0;
  e = plant.init(robot, s, 1e-3, short_lengths, eq.pose);
  EXPECT_EQ(e.status, Status::kInvalidArgument);
  EXPECT_NE(e.message.find("cable 1"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace cdpr
