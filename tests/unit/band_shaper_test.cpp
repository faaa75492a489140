// The band shaper against an independent solver: GLPK's simplex on the plain linear program over
// positive impulses on a fine time grid, |V(f)| ≤ tol on a fine frequency grid through inscribed
// polygons, and bisection (regula falsi) on the duration. Over a grid of bands (ratios 1.2-10,
// dampings 0-0.1, tolerances 2-10 %) the designed shaper must be within 3 % of GLPK's shortest,
// positive, summing to 1, within the capacity, and meet the tolerance on a fine frequency grid.
#include <glpk.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "cdpr/capacity.hpp"
#include "cdpr/motion/band_shaper.hpp"

namespace cdpr {
namespace {

constexpr int kPolygon = 16;   // sides of the polygon inscribed in |V| = r
constexpr double kStep = 0.2;  // rad of phase per grid step, in time (at f_max) and frequency

struct Band {
  double f_min, f_max, zeta, tol;
};

// The least worst residual over positive impulses at t_j = j T / N (referred to T, as a shaper of
// duration T is): min ρ s.t. Re(e^{−iθ_p} V(f_m)) ≤ ρ cos(π/P) for every grid frequency and
// direction, ΣA = 1, A ≥ 0. Returns ρ (|V| ≤ ρ on the grid), or NaN if GLPK fails.
double glpk_least_residual(const Band& b, double T) {
  const double w_min = 2 * kPi * b.f_min, w_max = 2 * kPi * b.f_max, root = std::sqrt(1 - b.zeta * b.zeta);
  const int N = static_cast<int>(std::ceil(w_max * T / kStep));
  const int M = static_cast<int>(std::ceil((w_max - w_min) * T / kStep)) + 1;
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MIN);
  glp_add_cols(lp, N + 2);  // A_0 .. A_N, ρ
  for (int j = 1; j <= N + 1; ++j) glp_set_col_bnds(lp, j, GLP_LO, 0.0, 0.0);
  glp_set_col_bnds(lp, N + 2, GLP_FR, 0.0, 0.0);
  glp_set_obj_coef(lp, N + 2, 1.0);
  const int rows = 1 + M * kPolygon;
  glp_add_rows(lp, rows);
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  auto put = [&](int i, int j, double v) { ia.push_back(i), ja.push_back(j), ar.push_back(v); };
  glp_set_row_bnds(lp, 1, GLP_FX, 1.0, 1.0);
  for (int j = 0; j <= N; ++j) put(1, j + 1, 1.0);
  const double shrink = std::cos(kPi / kPolygon);
  for (int m = 0; m < M; ++m) {
    const double w = M > 1 ? w_min + (w_max - w_min) * m / (M - 1) : w_min;
    for (int p = 0; p < kPolygon; ++p) {
      const int i = 2 + m * kPolygon + p;
      const double theta = 2 * kPi * p / kPolygon;
      glp_set_row_bnds(lp, i, GLP_UP, 0.0, 0.0);
      for (int j = 0; j <= N; ++j) {
        const double t = T * j / N;
        put(i, j + 1, std::exp(-b.zeta * w * (T - t)) * std::cos(root * w * t - theta));
      }
      put(i, N + 2, -shrink);
    }
  }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.meth = GLP_DUALP;
  const int rc = glp_simplex(lp, &parm);
  const double rho = rc == 0 && glp_get_status(lp) == GLP_OPT ? glp_get_obj_val(lp) : std::nan("");
  glp_delete_prob(lp);
  return rho;
}

// GLPK's shortest duration: regula falsi (Illinois) on ρ(T) − tol within [lo, hi], to 0.1 %.
double glpk_shortest(const Band& b, double lo, double hi) {
  double g_lo = glpk_least_residual(b, lo) - b.tol, g_hi = glpk_least_residual(b, hi) - b.tol;
  for (int grow = 0; grow < 8 && g_lo <= 0.0; ++grow)
    hi = lo, g_hi = g_lo, lo *= 0.9, g_lo = glpk_least_residual(b, lo) - b.tol;
  for (int grow = 0; grow < 8 && g_hi > 0.0; ++grow)
    lo = hi, g_lo = g_hi, hi *= 1.1, g_hi = glpk_least_residual(b, hi) - b.tol;
  if (!(g_lo > 0.0) || !(g_hi <= 0.0)) return std::nan("");
  int side = 0;
  for (int it = 0; it < 30 && hi / lo - 1.0 > 1e-3; ++it) {
    double T = hi - g_hi * (hi - lo) / (g_hi - g_lo);
    T = std::fmin(std::fmax(T, lo + 0.05 * (hi - lo)), hi - 0.05 * (hi - lo));
    const double g = glpk_least_residual(b, T) - b.tol;
    if (!std::isfinite(g)) return std::nan("");
    if (g <= 0.0) {
      hi = T, g_hi = g;
      if (side == 1) g_lo *= 0.5;
      side = 1;
    } else {
      lo = T, g_lo = g;
      if (side == -1) g_hi *= 0.5;
      side = -1;
    }
  }
  return hi;
}

double worst_on_band(const InputShaper& s, const Band& b, int points) {
  double worst = 0.0;
  for (int j = 0; j <= points; ++j)
    worst = std::fmax(worst, residual_vibration(s, b.f_min + (b.f_max - b.f_min) * j / points, b.zeta));
  return worst;
}

void check_against_glpk(const Band& b) {
  InputShaper s;
  BandShaperReport report;
  ASSERT_EQ(band_shaper(b.f_min, b.f_max, b.zeta, b.tol, s, &report), Status::kOk);
  ASSERT_EQ(validate_shaper(s), Status::kOk);  // positive, ascending from 0, ΣA = 1
  ASSERT_LE(s.count, kMaxImpulses);
  double sum = 0.0;
  for (int i = 0; i < s.count; ++i) {
    EXPECT_GT(s.impulses[i].a, 0.0);
    sum += s.impulses[i].a;
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  const double worst = worst_on_band(s, b, 20000);
  EXPECT_LE(worst, b.tol);
  const double ours = s.duration();
  const double glpk = glpk_shortest(b, 0.99 * ours, 1.01 * ours);
  ASSERT_TRUE(std::isfinite(glpk)) << "GLPK found no bracket";
  std::printf(
      "[%.3g, %.3g] Hz (ratio %4.1f) zeta %.2f tol %.2f: %2d impulses %.4f s, GLPK %.4f s (%+.2f %%), "
      "none below %.4f s, worst %.4f\n",
      b.f_min, b.f_max, b.f_max / b.f_min, b.zeta, b.tol, s.count, ours, glpk, 100.0 * (ours / glpk - 1.0),
      report.lower_bound, worst);
  EXPECT_LE(ours, 1.03 * glpk);
  EXPECT_GE(ours, 0.97 * glpk);
  // The dual certificate: no positive shaper shorter than lower_bound meets the tolerance, so it
  // cannot be above GLPK's (grid, polygon: slightly conservative) shortest.
  EXPECT_LE(report.lower_bound, glpk * 1.005);
}

// The four bands of issue 23 at the default 5 %, undamped.
TEST(BandShaperVsGlpk, TheIssueBands) {
  for (const Band& b :
       {Band{1.19, 2.21, 0.0, 0.05}, Band{1.0, 4.0, 0.0, 0.05}, Band{0.69, 1.94, 0.0, 0.05}, Band{0.5, 5.0, 0.0, 0.05}})
    check_against_glpk(b);
}

// Ratios 1.2-10, each with the three (damping, tolerance) pairs that cover 0-0.1 and 2-10 %.
TEST(BandShaperVsGlpk, AGridOfBandsDampingsAndTolerances) {
  const double pairs[3][2] = {{0.0, 0.02}, {0.05, 0.10}, {0.1, 0.05}};
  int k = 0;
  for (double ratio : {1.2, 2.0, 3.0, 5.0, 10.0})
    for (const auto& zt : pairs) {
      const double f_min = 0.6 + 0.2 * (k++ % 4);  // vary the absolute frequency too
      check_against_glpk(Band{f_min, ratio * f_min, zt[0], zt[1]});
    }
}

TEST(BandShaperVsGlpk, ANarrowBandAndASingleFrequency) {
  check_against_glpk(Band{1.5, 1.55, 0.02, 0.05});
  InputShaper s;
  ASSERT_EQ(band_shaper(1.7, 1.7, 0.0, 0.05, s), Status::kOk);
  EXPECT_LE(residual_vibration(s, 1.7, 0.0), 0.05);
  // A single frequency at 5 %: shorter than ZV (half a period), as a tolerance allows.
  EXPECT_LT(s.duration(), 0.5 / 1.7);
}

}  // namespace
}  // namespace cdpr
