// Property: wherever the model's equilibrium is stable and the prescribed motion well-posed (the
// planner accepts the move: both ends, the path, the zero dynamics of the point it prescribes), the
// generator's internal dynamics over a move stay finite and close to the plant's (host/sim/plant,
// stiff cables, no damping) driven by the same cable lengths. Seeded random robots: 2-5 cables,
// pulleys around a room, attachments on a plate, the centre of mass above or below the attachments,
// P at G or away from it, poses off-centre (tilted equilibria).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "cdpr/host/sim/plant.hpp"
#include "cdpr/motion/planner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct Drawn {
  Robot robot;
  Vec6<double> from, to;
  bool p_at_g = false;
  double com_height = 0.0;  // G above (+) or below (−) the attachments' mean, m
};

Drawn draw(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double a, double b) { return a + (b - a) * u(rng); };
  Drawn d;
  Robot& r = d.robot;
  r.n = n;
  std::snprintf(r.name, kNameCapacity, "random-%d", n);
  const double radius = in(1.5, 2.5), height = in(2.0, 3.0), plate = in(0.1, 0.25);
  for (int i = 0; i < n; ++i) {
    Cable& c = r.cables[i];
    std::snprintf(c.name, kNameCapacity, "%d", i + 1);
    // Two cables: both pulleys in the x-z plane. More: around the room, not evenly.
    const double phi = n == 2 ? kPi * i : 2.0 * kPi * i / n + in(-0.3, 0.3);
    c.d = Vec3<double>(radius * std::cos(phi), radius * std::sin(phi), height);
    c.radius = 0.03;
    c.z = Vec3<double>::UnitZ();                             // winches on the floor, the cable comes up into the pulley
    c.x = -Vec3<double>(std::cos(phi), std::sin(phi), 0.0);  // towards the room's middle
    c.y = c.z.cross(c.x);
    // The plate's attachments: turned and perturbed from the pulleys' layout (a similar one is singular
    // for 5 cables), with a little height.
    const double psi = phi + in(-0.5, 0.5);
    c.attachment = Vec3<double>(plate * std::cos(psi), plate * std::sin(psi), in(-0.03, 0.03));
    c.winch.node_id = i + 1;
  }
  r.mass = in(1.0, 5.0);
  const double a = 2 * plate, b = 2 * plate, h = 0.05;
  r.inertia_com = Mat3<double>::Zero();
  r.inertia_com.diagonal() << r.mass * (b * b + h * h) / 12, r.mass * (a * a + h * h) / 12,
      r.mass * (a * a + b * b) / 12;
  Vec3<double> mean = Vec3<double>::Zero();
  for (int i = 0; i < n; ++i) mean += r.cables[i].attachment / n;
  d.com_height = in(-0.15, 0.08);
  r.com = mean + Vec3<double>(in(-0.03, 0.03), in(-0.03, 0.03), d.com_height);
  // P at G, or away from it (the robot file's P anywhere on the plate).
  d.p_at_g = u(rng) < 0.4;
  const Vec3<double> shift = d.p_at_g ? r.com : Vec3<double>(in(-0.1, 0.1), in(-0.1, 0.1), in(-0.1, 0.1));
  for (int i = 0; i < n; ++i) r.cables[i].attachment -= shift;
  r.com -= shift;
  const double reach = 0.35 * radius;
  d.from = test::pose(in(-reach, reach), n == 2 ? 0.0 : in(-reach, reach), height - in(0.8, 1.6), 0, 0, 0);
  d.to = d.from;
  d.to[0] += in(-0.3, 0.3);
  if (n > 2) d.to[1] += in(-0.3, 0.3);
  d.to[2] += in(-0.2, 0.2);
  if (n >= 4) d.to[5] = in(-0.1, 0.1);
  return d;
}

struct Gap {
  double worst = 0.0;  // largest |ζ_f,plant − ζ_f,generator| over the move and a second after (rad or m)
  double swing = 0.0;  // largest |ζ_f,generator − ζ_f,start| over the same time
  bool finite = true;
};

// Drives the plant with the generator's lengths, period by period (linear within), and compares.
Gap compare(const Robot& robot, const Plan& plan) {
  Gap g;
  SetpointGenerator gen;
  if (gen.arm(robot, plan) != Status::kOk) return Gap{1e300, 0.0, false};
  host::PlantSettings s;
  s.ea = 1e6;
  s.cable_damping = 0.02;
  s.linear_damping = 0.0;
  s.angular_damping = 0.0;
  Setpoint sp;
  EXPECT_EQ(gen.process(0.0, sp), Status::kOk);
  host::Plant plant;
  const host::Error init_error = plant.init(robot, s, plan.control_period, sp.lengths, sp.pose);
  EXPECT_FALSE(init_error) << init_error.message;
  const Vec6<double> rest = plant.pose();
  const double end = plan.motion.duration() + 1.0;
  VecN<double> prev = sp.lengths;
  for (int k = 1; k * plan.control_period <= end; ++k) {
    if (gen.process(k * plan.control_period, sp) != Status::kOk) return Gap{1e300, 0.0, false};
    const int m = plant.substeps();
    for (int q = 0; q < m; ++q) {
      VecN<double> a = prev + (sp.lengths - prev) * (double(q) / m),
                   b = prev + (sp.lengths - prev) * (double(q + 1) / m);
      if (plant.integrate(a.data(), b.data(), plan.control_period / m) != Status::kOk) return Gap{1e300, 0.0, false};
    }
    prev = sp.lengths;
    const Vec6<double> pose = plant.pose();
    for (int j = 0; j < plan.controlled.free_count(); ++j) {
      const int c = plan.controlled.free_at(j);
      // The plant rests where its stretched cables put it: compare departures from each one's rest.
      const double gap = std::fabs((pose[c] - rest[c]) - (sp.pose[c] - plan.start[c]));
      g.finite = g.finite && std::isfinite(gap) && sp.pose.allFinite() && sp.lengths.allFinite();
      g.worst = std::fmax(g.worst, gap);
      g.swing = std::fmax(g.swing, std::fabs(sp.pose[c] - plan.start[c]));
    }
  }
  return g;
}

// The drawn robot's move as the planner plans it with `kind` (for 5 cables, at held angles e2 e3
// where the platform rests taut), and checked by the dry run: false where no stable, taut,
// well-posed move exists (a cable would slacken and the plant would leave the model).
bool planned_move(const Drawn& d, int n, LawKind kind, Plan& plan, PlanReport& report) {
  MoveRequest r;
  r.from = d.from;
  r.to = d.to;
  r.controlled = test::controlled(n);
  if (n == 5) {  // one free coordinate: a 5-cable platform rests only at some held angles e2, e3
    bool found = false;
    for (int a = 0; a < 25 && !found; ++a) {
      Vec6<double> held = d.from;
      held[4] = -0.4 + 0.2 * (a % 5);
      held[5] = -0.4 + 0.2 * (a / 5);
      EquilibriumAnalysis eq;
      if (analyse_at_controlled(d.robot, r.controlled, held, AnalysisOptions{}, eq) == Status::kOk &&
          eq.tensions.minCoeff() > 2.0) {
        found = true;
        r.from[4] = r.to[4] = held[4];
        r.from[5] = held[5];
        r.to[5] = held[5] + 0.5 * (d.to[5] - d.from[5]);
      }
    }
  }
  r.kind = kind;
  r.T = 2.0;
  r.hold_time = 0.5;
  r.min_tension = 0.5;
  if (plan_move(d.robot, r, plan, report) != Status::kOk) return false;
  SetpointGenerator check;
  TensionPrediction p;
  return check.check_and_arm(d.robot, plan, &p) == Status::kOk;
}

TEST(InternalDynamicsProperty, GeneratorFollowsThePlantWhereverTheMoveIsWellPosed) {
  std::mt19937 rng(20261217);
  int drawn = 0, compared = 0, moved_point = 0, p_unstable = 0, p_away = 0, below = 0, above = 0;
  double worst_gap = 0.0, worst_ratio = 0.0, largest_tilt = 0.0;
  int per_n[6] = {0, 0, 0, 0, 0, 0};
  for (int trial = 0; trial < 200 && compared < 40; ++trial) {
    const int n = 2 + trial % 4;
    const Drawn d = draw(rng, n);
    ASSERT_TRUE(validate_robot(d.robot).ok()) << validate_robot(d.robot).reason;
    ++drawn;
    Plan plan;
    PlanReport report;
    if (!planned_move(d, n, LawKind::kStandard, plan, report)) continue;
    const Gap g = compare(d.robot, plan);
    ASSERT_TRUE(g.finite) << "trial " << trial;
    ++compared;
    ++per_n[n];
    moved_point += report.point != ControlledPoint::kOrigin;
    p_unstable += !report.origin_zero_dynamics.stable;
    p_away += !d.p_at_g;
    (d.com_height < 0 ? below : above) += 1;
    largest_tilt = std::fmax(largest_tilt, std::fmax(std::fabs(plan.start[3]), std::fabs(plan.start[4])));
    worst_gap = std::fmax(worst_gap, g.worst);
    worst_ratio = std::fmax(worst_ratio, g.worst / std::fmax(g.swing, 1e-3));
    // Close: a few per cent of the swing (the plant's cables stretch, the model's do not), plus 1 mrad.
    EXPECT_LT(g.worst, 0.05 * g.swing + 1e-3) << "trial " << trial << " n " << n << " swing " << g.swing;
  }
  std::printf(
      "property: %d robots drawn, %d moves compared against the plant (%d with G below the attachments, %d above; "
      "%d with P away from G; P's zero dynamics unstable in %d, planned with another point in %d); largest "
      "start tilt %.3f rad; worst gap %.2e (rad or m), %.3f of the swing; compared with 2, 3, 4, 5 cables: %d %d %d "
      "%d\n",
      drawn, compared, below, above, p_away, p_unstable, moved_point, largest_tilt, worst_gap, worst_ratio, per_n[2],
      per_n[3], per_n[4], per_n[5]);
  EXPECT_GE(compared, 30);
  for (int n = 2; n <= 5; ++n) EXPECT_GE(per_n[n], 3) << n << " cables";
}

// The stream of lengths at the planned step and at h/2 against h/16, over the move and its hold.
struct Convergence {
  double at_h = 0.0, at_half = 0.0;  // m
  bool ok = false;
};
Convergence convergence(const Robot& robot, const Plan& plan) {
  Convergence c;
  std::vector<VecN<double>> streams[3];
  const int factors[3] = {1, 2, 16};
  const int periods = static_cast<int>(std::ceil((plan.motion.duration() + plan.hold_time) / plan.control_period));
  for (int k = 0; k < 3; ++k) {
    Plan finer = plan;
    finer.substeps = plan.substeps * factors[k];
    SetpointGenerator gen;
    if (gen.arm(robot, finer) != Status::kOk) return c;
    for (int q = 0; q <= periods; ++q) {
      Setpoint sp;
      if (gen.process(q * plan.control_period, sp) != Status::kOk) return c;
      streams[k].push_back(sp.lengths);
    }
  }
  for (int q = 0; q <= periods; ++q) {
    c.at_h = std::fmax(c.at_h, (streams[0][q] - streams[2][q]).cwiseAbs().maxCoeff());
    c.at_half = std::fmax(c.at_half, (streams[1][q] - streams[2][q]).cwiseAbs().maxCoeff());
  }
  c.ok = true;
  return c;
}

// Property: on seeded random robots (2-5 cables, the draws above) and shaped moves (a corner at every
// impulse and trapezoid corner, where the multistep integration restarts), the stream of lengths
// converges at fourth order: the error at the planned step against steps 16 times shorter falls
// 11 to 22 times at half the step (Bogacki–Shampine alone: 8.0-8.1), and stays below 1e-7 m (4.3e-8 m
// on the worst draw, the third-order integration 1.8e-7 m; the prototypes' moves: 2e-10 m).
TEST(InternalDynamicsProperty, LengthsConvergeAtFourthOrderOnRandomRobots) {
  std::mt19937 rng(20261218);
  int compared = 0, per_n[6] = {0, 0, 0, 0, 0, 0};
  double worst = 0.0, lowest_ratio = 1e300, highest_ratio = 0.0;
  for (int trial = 0; trial < 200 && compared < 24; ++trial) {
    const int n = 2 + trial % 4;
    const Drawn d = draw(rng, n);
    Plan plan;
    PlanReport report;
    if (!planned_move(d, n, LawKind::kShaped, plan, report)) continue;
    const Convergence c = convergence(d.robot, plan);
    ASSERT_TRUE(c.ok) << "trial " << trial;
    ++compared;
    ++per_n[n];
    worst = std::fmax(worst, c.at_h);
    EXPECT_LT(c.at_h, 1e-7) << "trial " << trial << " n " << n;
    // Where the error is at round-off (a move with hardly any swing) its ratio says nothing.
    if (c.at_h > 1e-12) {
      const double ratio = c.at_h / c.at_half;
      lowest_ratio = std::fmin(lowest_ratio, ratio);
      highest_ratio = std::fmax(highest_ratio, ratio);
      EXPECT_GT(ratio, 11.0) << "trial " << trial << " n " << n << ": " << c.at_h << " vs " << c.at_half;
      EXPECT_LT(ratio, 22.0) << "trial " << trial << " n " << n << ": " << c.at_h << " vs " << c.at_half;
    }
  }
  std::printf(
      "convergence: %d shaped moves (2, 3, 4, 5 cables: %d %d %d %d); worst length error at the planned step "
      "%.2e m; error ratio h to h/2 %.1f-%.1f\n",
      compared, per_n[2], per_n[3], per_n[4], per_n[5], worst, lowest_ratio, highest_ratio);
  EXPECT_GE(compared, 16);
  for (int n = 2; n <= 5; ++n) EXPECT_GE(per_n[n], 2) << n << " cables";
}

}  // namespace
}  // namespace cdpr
