// The band shaper's LP solver (solver/dense_simplex.hpp) on its own, against an independent one
// (GLPK's simplex): seeded random LPs max c·x s.t. A x ≤ b, x ≥ 0, grown a row and a column at a
// time and shrunk by eviction, as a column-and-row generation method uses it; the optimum, the
// primal and dual solutions read back from the tableau, and the capacity refusals.
#include <glpk.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "cdpr/solver/dense_simplex.hpp"

namespace cdpr {
namespace {

constexpr int kRows = 12, kCols = 14;
using Simplex = DenseSimplex<kRows, kCols>;

// The LP as the test keeps it: dense A (rows × cols), b, c.
struct Problem {
  std::vector<std::vector<double>> A;
  std::vector<double> b, c;
  int rows() const { return static_cast<int>(b.size()); }
  int cols() const { return static_cast<int>(c.size()); }
};

double glpk_optimum(const Problem& p) {
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MAX);
  glp_add_rows(lp, p.rows());
  glp_add_cols(lp, p.cols());
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  for (int i = 0; i < p.rows(); ++i) {
    glp_set_row_bnds(lp, i + 1, GLP_UP, 0.0, p.b[i]);
    for (int j = 0; j < p.cols(); ++j) ia.push_back(i + 1), ja.push_back(j + 1), ar.push_back(p.A[i][j]);
  }
  for (int j = 0; j < p.cols(); ++j) {
    glp_set_col_bnds(lp, j + 1, GLP_LO, 0.0, 0.0);
    glp_set_obj_coef(lp, j + 1, p.c[j]);
  }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  EXPECT_EQ(glp_simplex(lp, &parm), 0);
  EXPECT_EQ(glp_get_status(lp), GLP_OPT);
  const double v = glp_get_obj_val(lp);
  glp_delete_prob(lp);
  return v;
}

// x from the tableau (basic structural columns), and the check that it is feasible with c·x at the
// tableau's objective; the duals y ≥ 0 with yᵀA ≥ c (dual feasible) and b·y the same objective.
void expect_optimal_pair(const Simplex& s, const Problem& p, double optimum) {
  std::vector<double> x(p.cols(), 0.0), y(p.rows(), 0.0);
  for (int r = 0; r < s.rows(); ++r)
    if (s.basis(r) < Simplex::kSlack) x[s.basis(r)] = s.value(r);
  for (int i = 0; i < p.rows(); ++i) y[i] = s.dual(i);
  double cx = 0.0, by = 0.0;
  for (int j = 0; j < p.cols(); ++j) {
    EXPECT_GE(x[j], -1e-9);
    cx += p.c[j] * x[j];
    double col = 0.0;
    for (int i = 0; i < p.rows(); ++i) col += y[i] * p.A[i][j];
    EXPECT_GE(col, p.c[j] - 1e-9) << "dual infeasible at column " << j;
  }
  for (int i = 0; i < p.rows(); ++i) {
    double ax = 0.0;
    for (int j = 0; j < p.cols(); ++j) ax += p.A[i][j] * x[j];
    EXPECT_LE(ax, p.b[i] + 1e-9) << "row " << i;
    EXPECT_GE(y[i], -1e-9);
    by += p.b[i] * y[i];
  }
  EXPECT_NEAR(cx, optimum, 1e-9 * std::fmax(1.0, std::fabs(optimum)));
  EXPECT_NEAR(by, optimum, 1e-9 * std::fmax(1.0, std::fabs(optimum)));
  EXPECT_NEAR(s.objective(), optimum, 1e-9 * std::fmax(1.0, std::fabs(optimum)));
}

// Grows the LP in random order (a row: dual simplex; a column: primal simplex), checking the
// optimum against GLPK after each, then evicts and checks again: 200 seeded LPs.
TEST(DenseSimplex, GrownAndShrunkAgainstGlpk) {
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<double> entry(1.0, 3.0), rhs(0.5, 2.0), cost(0.2, 1.5);
  int checks = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Simplex s;
    s.clear();
    Problem p;
    const int target_rows = 2 + trial % (kRows - 1), target_cols = 2 + (trial * 7) % (kCols - 1);
    while (p.rows() < target_rows || p.cols() < target_cols) {
      const bool row = p.cols() >= target_cols || (p.rows() < target_rows && rng() % 2 == 0);
      if (row) {
        std::vector<double> a(p.cols());
        for (double& v : a) v = entry(rng);
        const double bi = rhs(rng);
        p.A.push_back(a);
        p.b.push_back(bi);
        ASSERT_TRUE(s.add_row(a.data(), bi));
        ASSERT_TRUE(s.solve_dual(400));
      } else {
        std::vector<double> a(p.rows());
        for (double& v : a) v = entry(rng);
        const double cj = cost(rng);
        for (int i = 0; i < p.rows(); ++i) p.A[i].push_back(a[i]);
        p.c.push_back(cj);
        ASSERT_TRUE(s.add_column(a.data(), cj));
      }
      if (p.rows() == 0) continue;  // no row yet: max c·x is unbounded (the unbounded test below)
      ASSERT_TRUE(s.solve_primal(400));
      if (p.cols() > 0) {
        expect_optimal_pair(s, p, glpk_optimum(p));
        ++checks;
      }
    }
    // Evict the least binding row and a nonbasic column, as the band shaper does at capacity; the
    // solver moves the last row (column) into the freed place: mirror it, then re-solve.
    const int last_row = p.rows() - 1, pr = s.evict_row();
    if (pr >= 0) {
      p.A[pr] = p.A[last_row];
      p.b[pr] = p.b[last_row];
      p.A.pop_back();
      p.b.pop_back();
    }
    const int last_col = p.cols() - 1, pc = s.evict_column();
    if (pc >= 0) {
      for (auto& r : p.A) r[pc] = r[last_col], r.pop_back();
      p.c[pc] = p.c[last_col];
      p.c.pop_back();
    }
    ASSERT_TRUE(s.solve_dual(400));
    ASSERT_TRUE(s.solve_primal(400));
    if (p.rows() > 0 && p.cols() > 0) {
      expect_optimal_pair(s, p, glpk_optimum(p));
      ++checks;
    }
  }
  std::printf("dense simplex: %d optima against GLPK (200 seeded LPs grown and shrunk)\n", checks);
}

// At capacity a row or a column is refused and nothing changes.
TEST(DenseSimplex, RefusesBeyondItsCapacity) {
  DenseSimplex<2, 2> s;
  s.clear();
  const double a0[2] = {}, one[2] = {1.0, 1.0};
  ASSERT_TRUE(s.add_column(a0, 1.0));
  ASSERT_TRUE(s.add_column(a0, 1.0));
  EXPECT_FALSE(s.add_column(a0, 1.0));
  ASSERT_TRUE(s.add_row(one, 1.0));
  ASSERT_TRUE(s.add_row(one, 2.0));
  ASSERT_TRUE(s.solve_primal(100));
  const double before = s.objective();
  EXPECT_FALSE(s.add_row(one, 0.5));
  EXPECT_EQ(s.rows(), 2);
  EXPECT_EQ(s.cols(), 2);
  EXPECT_EQ(s.objective(), before);
  EXPECT_NEAR(before, 1.0, 1e-12);  // x1 + x2 ≤ 1 binds
}

// An unbounded LP (no row holds a column with a positive cost) is said, not looped on.
TEST(DenseSimplex, SaysUnboundedAndStopsAtItsPivotBound) {
  DenseSimplex<2, 2> s;
  s.clear();
  const double none[1] = {};
  ASSERT_TRUE(s.add_column(none, 1.0));
  EXPECT_FALSE(s.solve_primal(100));  // max x with no constraint
}

}  // namespace
}  // namespace cdpr
