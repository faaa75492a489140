// The elastic catenary of one cable (statics/elastic_catenary.hpp) against an independent route:
// the hanging elastic cable's equations integrated by a fine RK4 from A with the solution's forces
// must arrive at B; a lumped chain of masses on springs, relaxed to rest, must hang with the same
// end forces; vanishing weight gives the straight elastic cable; the derivatives match finite
// differences; seeded random spans of every slope, taut and slack.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/SparseLU>

#include "cdpr/statics/elastic_catenary.hpp"

namespace cdpr {
namespace {

const Vec3<double> kUp(0, 0, 1);

CatenaryInput<double> input(const Vec3<double>& b, const Vec3<double>& a, double L, double w, double ea) {
  return CatenaryInput<double>{b, a, kUp, L, w, ea};
}

// The cable's ODE in the unstretched arc length s from A: with the tension (H, V_A + w s) the cable's
// tangent is (H, V)/T and its stretch 1 + T/EA; integrated by RK4 to s_end with `steps` steps (not
// the closed forms).
Vec3<double> integrate_from_end(const CatenaryInput<double>& in, const CatenarySolution<double>& sol, int steps,
                                double s_end = -1) {
  if (s_end < 0) s_end = in.length;
  const Vec3<double> e_h = (in.start - in.end - kUp * kUp.dot(in.start - in.end)).normalized();
  const double ea_inv = in.ea > 0 ? 1.0 / in.ea : 0.0;
  auto rate = [&](double s) {
    const double V = sol.vertical_end + in.weight * s, H = sol.horizontal;
    const double T = std::hypot(H, V);
    return Eigen::Vector2d(H / T + H * ea_inv, V / T + V * ea_inv);
  };
  Eigen::Vector2d p(0, 0);
  const double h = s_end / steps;
  for (int k = 0; k < steps; ++k) {
    const double s = k * h;
    const Eigen::Vector2d k1 = rate(s), k2 = rate(s + h / 2), k4 = rate(s + h);
    p += h / 6 * (k1 + 4 * k2 + k4);  // the rate does not depend on p: RK4 is Simpson's rule here
  }
  return in.end + p[0] * e_h + p[1] * kUp;
}

TEST(ElasticCatenary, ArrivesAtTheExitPointByTheCablesOwnEquations) {
  // The stadium's cable: 58 m of horizontal run, 17 m of rise, 0.05 kg/m, EA 2e6 N.
  const CatenaryInput<double> in = input({-49.8, -29.9, 29.8}, {-0.3, -0.3, 12.6}, 60.5, 0.49, 2e6);
  CatenarySolution<double> sol;
  ASSERT_EQ(solve_catenary(in, sol), Status::kOk);
  EXPECT_LT((integrate_from_end(in, sol, 4000) - in.start).norm(), 1e-9);
  EXPECT_LE(sol.report.iterations, 8);
  // The supports carry the cable's weight between them.
  EXPECT_LT((sol.force_end + sol.force_start + in.weight * in.length * kUp).norm(), 1e-9);
  // dT = w dz/(1 + T/EA) along the cable: T_B − T_A is w Δz but for the stretch.
  const double wdz = in.weight * (in.start - in.end).z();
  EXPECT_NEAR(sol.tension_start - sol.tension_end, wdz, 1e-9 + 2 * wdz * sol.tension_start / in.ea);
}

// A lumped chain of n elastic segments (EA/(L/n) each; every inner node carries w L/n, the two end
// nodes half of it, which the supports take), its inner nodes' static balance solved by Newton from
// the catenary's points: the force it puts on A, with A's half node.
Vec3<double> chain_end_force(const CatenaryInput<double>& in, const CatenarySolution<double>& sol, int n) {
  const int m = n - 1;  // inner nodes
  const double l0 = in.length / n, k = in.ea / l0, node_weight = in.weight * in.length / n;
  Eigen::VectorXd q(3 * m);
  for (int j = 0; j < m; ++j) q.segment<3>(3 * j) = integrate_from_end(in, sol, 200, (j + 1) * l0);
  auto node = [&](int j) -> Vec3<double> {
    if (j == 0) return in.end;
    if (j == n) return in.start;
    return q.segment<3>(3 * (j - 1));
  };
  for (int it = 0; it < 50; ++it) {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(3 * m);
    std::vector<Eigen::Triplet<double>> entries;
    auto add = [&](int row_node, int col_node, const Mat3<double>& b) {
      for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) entries.emplace_back(3 * (row_node - 1) + i, 3 * (col_node - 1) + c, b(i, c));
    };
    for (int j = 0; j < n; ++j) {  // segment j: node j → node j + 1, pulling node j towards j + 1
      const Vec3<double> d = node(j + 1) - node(j);
      const double len = d.norm(), T = k * (len - l0);
      const Mat3<double> tt = d * d.transpose() / (len * len);
      const Mat3<double> Kseg = k * tt + (T / len) * (Mat3<double>::Identity() - tt);  // ∂f/∂node(j + 1)
      const bool inner_j = j >= 1, inner_next = j + 1 <= m;
      if (inner_j) r.segment<3>(3 * (j - 1)) += T * d / len;
      if (inner_next) r.segment<3>(3 * j) -= T * d / len;
      if (inner_j) add(j, j, -Kseg);
      if (inner_j && inner_next) add(j, j + 1, Kseg);
      if (inner_next) add(j + 1, j + 1, -Kseg);
      if (inner_j && inner_next) add(j + 1, j, Kseg);
    }
    for (int j = 0; j < m; ++j) r[3 * j + 2] -= node_weight;
    if (r.lpNorm<Eigen::Infinity>() < 1e-10 * sol.tension_end) break;
    Eigen::SparseMatrix<double> J(3 * m, 3 * m);
    J.setFromTriplets(entries.begin(), entries.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(J);
    q -= lu.solve(r);
  }
  const Vec3<double> d = node(1) - in.end;
  return k * (d.norm() - l0) * d / d.norm() - 0.5 * node_weight * kUp;
}

TEST(ElasticCatenary, AgreesWithARelaxedLumpedChain) {
  const CatenaryInput<double> in = input({20, 0, 10}, {0, 0, 0}, 23.5, 20.0, 2e5);
  CatenarySolution<double> sol;
  ASSERT_EQ(solve_catenary(in, sol), Status::kOk);
  // The chain converges to the continuum as 1/n²: 100 and 200 segments.
  const Vec3<double> f100 = chain_end_force(in, sol, 100), f200 = chain_end_force(in, sol, 200);
  const double e100 = (f100 - sol.force_end).norm(), e200 = (f200 - sol.force_end).norm();
  std::printf("lumped chain against the catenary: %.3g N (100 segments), %.3g N (200) of %.1f N\n", e100, e200,
              sol.tension_end);
  EXPECT_LT(e200, 1e-4 * sol.tension_end);
  EXPECT_LT(e200, 0.4 * e100);  // second order
}

TEST(ElasticCatenary, VanishingWeightIsTheStraightElasticCable) {
  const Vec3<double> b(3, 1, 2), a(0.2, -0.1, 0.3);
  const double chord = (b - a).norm(), ea = 1e5, L = chord / (1 + 40 / ea);  // 40 N in the straight cable
  const Vec3<double> straight = 40.0 * (b - a) / chord;
  for (const double w : {0.0, 1e-9, 1e-6, 1e-3}) {
    CatenarySolution<double> sol;
    ASSERT_EQ(solve_catenary(input(b, a, L, w, ea), sol), Status::kOk) << w;
    // The weight w L shared by the two ends, and nothing else.
    EXPECT_LT((sol.force_end - straight).norm(), 1e-9 + 2 * w * L) << w;
    EXPECT_LT((sol.force_start + straight).norm(), 1e-9 + 2 * w * L) << w;
    EXPECT_NEAR(sol.tension_end, 40.0, 1e-9 + 2 * w * L) << w;
  }
  // The stiffness then is EA/L along the cable and T/chord across it.
  CatenarySolution<double> sol;
  ASSERT_EQ(solve_catenary(input(b, a, L, 0.0, ea), sol), Status::kOk);
  const Vec3<double> t = (b - a) / chord;
  const Mat3<double> K = (ea / L) * t * t.transpose() + (40.0 / chord) * (Mat3<double>::Identity() - t * t.transpose());
  EXPECT_LT((sol.force_end_rate + K).norm(), 1e-6 * K.norm());
}

// ∂force/∂A and ∂force/∂L against central differences of the solver itself.
void expect_derivatives(const CatenaryInput<double>& in) {
  CatenarySolution<double> sol;
  ASSERT_EQ(solve_catenary(in, sol), Status::kOk);
  const double h = 1e-6 * in.length;
  for (int k = 0; k < 4; ++k) {
    CatenaryInput<double> plus = in, minus = in;
    if (k < 3) {
      plus.end[k] += h;
      minus.end[k] -= h;
    } else {
      plus.length += h;
      minus.length -= h;
    }
    CatenarySolution<double> sp, sm;
    ASSERT_EQ(solve_catenary(plus, sp), Status::kOk);
    ASSERT_EQ(solve_catenary(minus, sm), Status::kOk);
    const Vec3<double> fd_end = (sp.force_end - sm.force_end) / (2 * h);
    const Vec3<double> fd_start = (sp.force_start - sm.force_start) / (2 * h);
    const Vec3<double> an_end = k < 3 ? Vec3<double>(sol.force_end_rate.col(k)) : sol.force_end_per_length;
    const Vec3<double> an_start = k < 3 ? Vec3<double>(-sol.force_end_rate.col(k)) : sol.force_start_per_length;
    const double scale = sol.force_end_rate.norm() + sol.force_end_per_length.norm();
    EXPECT_LT((fd_end - an_end).norm(), 1e-6 * scale) << k << "\n" << fd_end.transpose() << "\n" << an_end.transpose();
    EXPECT_LT((fd_start - an_start).norm(), 1e-6 * scale) << k;
  }
  EXPECT_LT((sol.force_end_rate - sol.force_end_rate.transpose()).norm(), 1e-9 * sol.force_end_rate.norm());
}

TEST(ElasticCatenary, DerivativesMatchFiniteDifferences) {
  expect_derivatives(input({-49.8, -29.9, 29.8}, {-0.3, -0.3, 12.6}, 60.5, 0.49, 2e6));  // the stadium
  expect_derivatives(input({10, 0, 0}, {0, 0, 0}, 14.0, 5.0, 0.0));                      // deep sag, inextensible
  expect_derivatives(input({1, 2, 3}, {0, 0, 0}, 3.74, 0.02, 1e5));                      // taut, steep
}

TEST(ElasticCatenary, SeededRandomSpansSolveAndArrive) {
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> u(-1, 1), ratio(0.97, 1.6), logw(-3, 2), logea(3, 9);
  int worst = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3<double> a(u(rng), u(rng), u(rng));
    Vec3<double> d(u(rng), u(rng), 2 * u(rng));
    if (d.head<2>().norm() < 0.02 * d.norm()) continue;  // near a plumb line: kSingular, tested below
    d *= std::pow(10.0, 2 * u(rng) + 1) / d.norm();      // 0.1 m to 1 km
    const double w = std::pow(10.0, logw(rng));
    const double ea = trial % 5 == 0 ? 0.0 : std::pow(10.0, logea(rng));
    double L = ratio(rng) * d.norm();
    if (ea == 0.0) L = std::max(L, 1.001 * d.norm());
    const CatenaryInput<double> in = input(a + d, a, L, w, ea);
    CatenarySolution<double> sol;
    ASSERT_EQ(solve_catenary(in, sol), Status::kOk) << trial;
    EXPECT_LT((integrate_from_end(in, sol, 4000) - in.start).norm(), 1e-7 * L) << trial;
    EXPECT_GT(sol.horizontal, 0.0);
    EXPECT_LE(sol.tension_lowest, std::min(sol.tension_end, sol.tension_start) + 1e-12);
    worst = std::max(worst, sol.report.iterations);
  }
  EXPECT_LE(worst, 30);
  std::printf("worst Newton iterations over 300 random spans: %d\n", worst);
}

TEST(ElasticCatenary, RefusesWhatHasNoCatenary) {
  CatenarySolution<double> sol;
  EXPECT_EQ(solve_catenary(input({1, 0, 1}, {0, 0, 0}, 0.0, 1.0, 1e5), sol), Status::kInvalidArgument);
  EXPECT_EQ(solve_catenary(input({1, 0, 1}, {0, 0, 0}, 2.0, -1.0, 1e5), sol), Status::kInvalidArgument);
  EXPECT_EQ(solve_catenary(input({1, 0, 1}, {0, 0, 0}, 1.0, 1.0, 0.0), sol), Status::kInvalidArgument);  // too short
  EXPECT_EQ(solve_catenary(input({1, 0, 1}, {0, 0, 0}, 2.0, 0.0, 1e5), sol), Status::kSlackCable);
  EXPECT_EQ(solve_catenary(input({0, 0, 3}, {0, 0, 0}, 3.0, 1.0, 1e5), sol), Status::kSingular);  // plumb line
  EXPECT_EQ(solve_catenary(input({1, 0, NAN}, {0, 0, 0}, 2.0, 1.0, 1e5), sol), Status::kNotFinite);
}

TEST(ElasticCatenary, IsTemplatedOnTheScalar) {
  CatenaryInput<long double> in{{20, 0, 10}, {0, 0, 0}, {0, 0, 1}, 23.5L, 20.0L, 2e5L};
  CatenarySolution<long double> sol;
  ASSERT_EQ(solve_catenary(in, sol), Status::kOk);
  CatenarySolution<double> ref;
  ASSERT_EQ(solve_catenary(input({20, 0, 10}, {0, 0, 0}, 23.5, 20.0, 2e5), ref), Status::kOk);
  EXPECT_NEAR(static_cast<double>(sol.tension_end), ref.tension_end, 1e-9 * ref.tension_end);
}

}  // namespace
}  // namespace cdpr
