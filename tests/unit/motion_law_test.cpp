// Motion laws, shaped laws and the exact single-mode oracle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cdpr/capacity.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/motion/shaped_law.hpp"

namespace cdpr {
namespace {

TEST(TrapezoidalLaw, BoundaryValuesContinuityAndDerivatives) {
  for (double alpha : {0.1, 0.2, 0.35, 0.5}) {
    TrapezoidalLaw law;
    ASSERT_EQ(make_trapezoid(1.5, alpha, law), Status::kOk);
    EXPECT_EQ(sample_law(law, 0.0).u, 0.0);
    EXPECT_NEAR(sample_law(law, 1.5).u, 1.0, 1e-15);
    EXPECT_NEAR(sample_law(law, 1.5 - 1e-12).u, 1.0, 1e-9);
    for (double edge : {alpha * 1.5, (1 - alpha) * 1.5}) {
      EXPECT_NEAR(sample_law(law, edge - 1e-9).u, sample_law(law, edge + 1e-9).u, 1e-8);
      EXPECT_NEAR(sample_law(law, edge - 1e-9).du, sample_law(law, edge + 1e-9).du, 1e-7);
    }
    const double h = 1e-6;
    for (int k = 1; k < 100; ++k) {
      const double t = 1.5 * k / 100.0 + 1e-4;
      const LawSample s = sample_law(law, t);
      EXPECT_NEAR(s.du, (sample_law(law, t + h).u - sample_law(law, t - h).u) / (2 * h), 1e-6);
      EXPECT_NEAR(s.ddu, (sample_law(law, t + h).du - sample_law(law, t - h).du) / (2 * h), 1e-4);
      EXPECT_GE(s.u, 0.0);
      EXPECT_LE(s.u, 1.0);
    }
  }
}

TEST(TrapezoidalLaw, TimeOptimalFromLimitsRespectsThemAndTouchesOne) {
  const double d[4] = {1.46, 1.37, 0.0, -0.12}, v[4] = {0.8, 0.8, 0.5, 0.3}, a[4] = {2.0, 2.0, 1.0, 1.0};
  TrapezoidalLaw law;
  ASSERT_EQ(time_optimal_trapezoid(d, v, a, 4, law), Status::kOk);
  double peak_v = 0, peak_a = 0;
  for (int k = 0; k <= 20000; ++k) {
    const LawSample s = sample_law(law, law.T * k / 20000.0);
    peak_v = std::fmax(peak_v, s.du);
    peak_a = std::fmax(peak_a, std::fabs(s.ddu));
  }
  EXPECT_NEAR(peak_v * d[0], v[0], 1e-3);  // the binding coordinate reaches its limits
  EXPECT_NEAR(peak_a * d[0], a[0], 1e-6);
  for (int k = 0; k < 4; ++k) {
    EXPECT_LE(peak_v * std::fabs(d[k]), v[k] + 1e-9);
    EXPECT_LE(peak_a * std::fabs(d[k]), a[k] + 1e-9);
  }
  // A short move never reaches the velocity limit: a triangle.
  const double small[1] = {0.01}, vs[1] = {1.0}, as[1] = {1.0};
  ASSERT_EQ(time_optimal_trapezoid(small, vs, as, 1, law), Status::kOk);
  EXPECT_EQ(law.alpha, 0.5);
  EXPECT_NEAR(law.T, 2 * std::sqrt(0.01), 1e-12);
}

TEST(TrapezoidalLaw, ImpossibleLimitsAreRefused) {
  TrapezoidalLaw law;
  const double d[2] = {1.0, 1.0}, v[2] = {1.0, 0.0}, a[2] = {1.0, 1.0}, nan[2] = {1.0, std::nan("")};
  EXPECT_EQ(time_optimal_trapezoid(d, v, a, 2, law), Status::kInvalidArgument);
  EXPECT_EQ(time_optimal_trapezoid(d, nan, a, 2, law), Status::kNotFinite);
  const double zero[2] = {0.0, 0.0}, ok[2] = {1.0, 1.0};
  EXPECT_EQ(time_optimal_trapezoid(zero, ok, ok, 2, law), Status::kInvalidArgument);  // nothing to move
  EXPECT_EQ(make_trapezoid(-1.0, 0.2, law), Status::kInvalidArgument);
  EXPECT_EQ(make_trapezoid(1.0, 0.6, law), Status::kInvalidArgument);
  EXPECT_EQ(make_trapezoid(1.0, 0.0, law), Status::kInvalidArgument);
}

// Positive shapers are convex combinations of shifted laws: they keep the velocity and
// acceleration limits of the law they shape.
TEST(ShapedLaw, PositiveShapersKeepTheLimits) {
  ShapedLaw plain{{1.5, 0.2}, unit_shaper()};
  double v0 = 0, a0 = 0;
  for (int k = 0; k <= 5000; ++k) {
    const LawSample s = sample_shaped(plain, 1.5 * k / 5000.0);
    v0 = std::fmax(v0, std::fabs(s.du));
    a0 = std::fmax(a0, std::fabs(s.ddu));
  }
  for (ShaperKind t : {ShaperKind::kZv, ShaperKind::kZvd, ShaperKind::kMzv, ShaperKind::kEi, ShaperKind::kEi3}) {
    ShapedLaw shaped{{1.5, 0.2}, {}};
    ASSERT_EQ(design_shaper(t, 1.7, 0.02, 0.05, shaped.shaper), Status::kOk);
    for (int k = 0; k <= 10000; ++k) {
      const LawSample s = sample_shaped(shaped, shaped.duration() * k / 10000.0);
      EXPECT_LE(std::fabs(s.du), v0 + 1e-12);
      EXPECT_LE(std::fabs(s.ddu), a0 + 1e-12);
      EXPECT_GE(s.u, -1e-15);
      EXPECT_LE(s.u, 1.0 + 1e-15);
    }
    EXPECT_NEAR(sample_shaped(shaped, shaped.duration()).u, 1.0, 1e-12);
  }
}

TEST(ShapedLaw, StreamedConvolutionMatchesTheAnalyticLaw) {
  ShapedLaw shaped{{1.2, 0.25}, {}};
  ASSERT_EQ(multi_mode_shaper(1.25, 2.75, shaped.shaper), Status::kOk);  // Δt = 0.25 s: on the 1 ms grid
  StreamShaper<2048> stream;
  ASSERT_EQ(stream.init(shaped.shaper, 1e-3), Status::kOk);
  EXPECT_LT(stream.max_rounding(), 1e-12);
  for (int k = 0; k <= 2500; ++k) {
    const double t = k * 1e-3;
    const double y = stream.push(sample_law(shaped.law, t).u);
    EXPECT_NEAR(y, sample_shaped(shaped, t).u, 1e-12) << t;
  }
  StreamShaper<100> short_history;
  EXPECT_EQ(short_history.init(shaped.shaper, 1e-3), Status::kInvalidArgument);  // 0.75 s > 100 samples
}

// One undamped mode q̈ = −ω²(q − u(t)) driven by the (shaped) law: after the move, the oscillation
// amplitude of q − 1 is |sinc(π f α T) sinc(π f (1−α) T)| V(f) exactly.
double simulated_residual(const ShapedLaw& law, double f) {
  const double w = 2 * kPi * f, h = 1e-4;
  double q = 0, p = 0;
  auto acc = [&](double t, double qq) { return -w * w * (qq - sample_shaped(law, t).u); };
  double t = 0;
  while (t < law.duration()) {
    const double k1q = p, k1p = acc(t, q);
    const double k2q = p + 0.5 * h * k1p, k2p = acc(t + 0.5 * h, q + 0.5 * h * k1q);
    const double k3q = p + 0.5 * h * k2p, k3p = acc(t + 0.5 * h, q + 0.5 * h * k2q);
    const double k4q = p + h * k3p, k4p = acc(t + h, q + h * k3q);
    q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    p += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
    t += h;
  }
  // Past the end u = 1: exact free oscillation about 1 (the step past duration is inside it).
  return std::hypot(q - 1.0, p / w);
}

TEST(ShapedLaw, ExactOracleForOneMode) {
  ShapedLaw plain{{1.5, 0.2}, unit_shaper()};
  ShapedLaw paper{{1.5, 0.2}, {}};
  ASSERT_EQ(multi_mode_shaper(1.19, 2.21, paper.shaper), Status::kOk);
  ShapedLaw zvd{{0.9, 0.3}, {}};
  ASSERT_EQ(design_shaper(ShaperKind::kZvd, 1.4, 0.0, 0.05, zvd.shaper), Status::kOk);
  // Jerk-limited base laws: one more factor |sinc(π f jerk_time)| in the oracle.
  ShapedLaw plain_jerk = plain, paper_jerk = paper;
  plain_jerk.jerk_time = 0.1;
  paper_jerk.jerk_time = 0.3;
  for (const ShapedLaw* law : {&plain, &paper, &zvd, &plain_jerk, &paper_jerk}) {
    for (double f : {0.6, 1.19, 1.5, 1.7, 2.21, 3.3}) {
      const double oracle = trapezoid_residual_ratio(*law, f);
      const double simulated = simulated_residual(*law, f);
      EXPECT_NEAR(simulated, oracle, 2e-4 + 1e-3 * oracle) << "f " << f;
    }
  }
}

// The jerk-limited law: u from 0 to 1 over T + jerk_time, u̇ and ü the derivatives of u (central
// differences), ü continuous (no step anywhere, also at a stop), |ü| and |u̇| within the trapezoid's,
// the jerk |dü/dt| within A / jerk_time; the integral used for u against quadrature.
TEST(ShapedLaw, JerkLimitedLawIsSmoothAndKeepsTheLimits) {
  const TrapezoidalLaw base{1.5, 0.2};
  const double A = law_acceleration(base), V = sample_law(base, 0.75).du;
  for (double stop : {kNoStop, 0.5}) {
    ShapedLaw law{base, unit_shaper()};
    law.jerk_time = 0.12;
    law.stop_at = stop;
    const double end = law.duration();
    EXPECT_NEAR(end, stopped_law_end(base, stop) + 0.12, 1e-15);
    EXPECT_EQ(sample_shaped(law, 0.0).u, 0.0);
    EXPECT_NEAR(sample_shaped(law, end).u, sample_stopped_law(base, stop, 10.0).u, 1e-12);
    const double h = 1e-5;
    double worst_du = 0, worst_ddu = 0, worst_jump = 0, worst_jerk = 0;
    for (double t = -0.05; t < end + 0.05; t += 1e-3) {
      const LawSample s = sample_shaped(law, t), a = sample_shaped(law, t - h), b = sample_shaped(law, t + h);
      worst_du = std::fmax(worst_du, std::fabs((b.u - a.u) / (2 * h) - s.du));
      worst_ddu = std::fmax(worst_ddu, std::fabs((b.du - a.du) / (2 * h) - s.ddu));
      worst_jump = std::fmax(worst_jump, std::fabs(b.ddu - a.ddu));
      worst_jerk = std::fmax(worst_jerk, std::fabs(b.ddu - a.ddu) / (2 * h));
      EXPECT_LE(std::fabs(s.ddu), A * (1 + 1e-12)) << t;
      EXPECT_LE(std::fabs(s.du), V * (1 + 1e-12)) << t;
    }
    EXPECT_LT(worst_du, 1e-8);
    EXPECT_LT(worst_ddu, h * A / 0.12);       // the jerk jumps at corners: central differences err by h·jerk there
    EXPECT_LT(worst_jump, 3 * h * A / 0.12);  // continuous: a change of at most 2h times the jerk
    EXPECT_LE(worst_jerk, A / 0.12 * (1 + 1e-6));
    // ∫₀ᵗ u against the midpoint rule.
    for (double t : {0.1, 0.3, 0.61, 1.2, 1.6, 2.5}) {
      double sum = 0.0;
      const int steps = 20000;
      for (int k = 0; k < steps; ++k) sum += sample_stopped_law(base, stop, (k + 0.5) * t / steps).u * t / steps;
      EXPECT_NEAR(integral_stopped_law(base, stop, t), sum, 1e-9) << t;
    }
  }
  // The corners an integrator cuts at: the trapezoid's and those plus the jerk time, ascending.
  ShapedLaw law{base, unit_shaper()};
  law.jerk_time = 0.12;
  LawCorners corners;
  corners.init(law);
  const double expected[] = {0.0, 0.12, 0.3, 0.42, 1.2, 1.32, 1.5, 1.62};
  double t = -1.0;
  for (double c : expected) {
    t = corners.next(t);
    EXPECT_NEAR(t, c, 1e-12);
  }
  EXPECT_EQ(corners.next(t), kNoStop);
}

// The piece cache against the sum over the impulses at random times and accelerations' times in the
// same piece (the generator's queries): the band shaper's many impulses, a jerk limit, a stop.
TEST(ShapedLaw, PieceCacheEqualsTheSumOverImpulses) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int variant = 0; variant < 4; ++variant) {
    ShapedLaw law{{2.39, 0.25}, {}};
    ASSERT_EQ(
        design_band_shaper(variant % 2 ? ShaperKind::kBand : ShaperKind::kMulti, 0.69, 1.94, 0.02, 0.05, law.shaper),
        Status::kOk);
    if (variant >= 2) law.jerk_time = 0.1;
    if (variant == 3) law.stop_at = 1.1;
    LawCorners corners;
    corners.init(law);
    ShapedLawPiece piece;
    double worst = 0.0;
    double t = -0.2;
    while (t < law.duration() + 0.5) {
      const double step = 1e-4 + 3e-3 * unit(rng);
      const double next = corners.next(t);
      // the generator's two kinds of query: a stage inside the piece, and its end with ü from the next
      const double accel_t = t + 0.5 * (next - t < step ? next - t : step);
      const LawSample a = piece.sample(law, corners, t, accel_t), b = sample_shaped(law, t, accel_t);
      worst = std::fmax(worst, std::fabs(a.u - b.u) + std::fabs(a.du - b.du) + std::fabs(a.ddu - b.ddu));
      t = next - t < step ? next : t + step;
    }
    EXPECT_LT(worst, 1e-12) << "variant " << variant;
    // An arbitrary query order (no monotone time) is answered exactly too.
    for (int k = 0; k < 2000; ++k) {
      const double q = law.duration() * (1.2 * unit(rng) - 0.1);
      const LawSample a = piece.sample(law, corners, q, q), b = sample_shaped(law, q, q);
      EXPECT_NEAR(a.u, b.u, 1e-12);
      EXPECT_NEAR(a.du, b.du, 1e-11);
      EXPECT_NEAR(a.ddu, b.ddu, 1e-10);
    }
  }
}

}  // namespace
}  // namespace cdpr
