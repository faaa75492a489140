// A dense simplex tableau of fixed capacity for the LPs
//   max c·x  s.t.  A x ≤ b,  x ≥ 0        (b ≥ 0 when a row enters: the slack basis is feasible)
// grown and shrunk a row or a column at a time, as a column-and-row generation method needs: a new
// row enters with its slack basic (the basis stays dual feasible: dual simplex), a new column enters
// nonbasic (the basis stays primal feasible: primal simplex). No heap, every loop bounded.
//
// Layout: tableau rows are the basic variables (one each); columns [0, n) the structural
// variables, [kSlack, kSlack + m) the rows' slacks, kRhs the basic values. z holds the reduced costs
// (z at the slacks: the duals y; z(kRhs): the objective). Because every row enters with its slack
// basic, the slack block of the tableau is B⁻¹: a new column's B⁻¹a is a product with it, and its
// reduced cost y·a − c.
//
// Used by the band shaper (motion/band_shaper.cpp): rows its cuts (ω, θ), columns its impulse times.
#pragma once

#include <Eigen/Core>

namespace cdpr {

template <int MaxRows, int MaxCols>
class DenseSimplex {
 public:
  static constexpr int kSlack = MaxCols;          // first slack column
  static constexpr int kRhs = MaxCols + MaxRows;  // the right-hand side column
  static constexpr int kWidth = kRhs + 1;
  static constexpr double kEps = 1e-9;  // pivot and reduced-cost threshold

  void clear() {
    m_ = n_ = 0;
    z_.setZero();
  }
  int rows() const { return m_; }
  int cols() const { return n_; }
  int basis(int r) const { return basis_[r]; }
  double value(int r) const { return tab_(r, kRhs); }  // the basic variable of row r
  double reduced_cost(int j) const { return z_(j); }   // column j (kSlack + p: the dual of row p)
  double dual(int p) const { return z_(kSlack + p); }
  double objective() const { return z_(kRhs); }
  // Row i of B⁻¹ (the slack block), m entries.
  const double* inverse_row(int i) const { return &tab_(i, kSlack); }
  double entry(int i, int j) const { return tab_(i, j); }
  bool is_basic(int c) const {
    for (int i = 0; i < m_; ++i)
      if (basis_[i] == c) return true;
    return false;
  }

  // The row a·x ≤ rhs (a: one entry per current column) with its slack basic, expressed in the
  // current basis. False, and nothing changed, when the rows are at capacity.
  bool add_row(const double* a, double rhs) {
    if (m_ >= MaxRows) return false;
    const int r = m_, p = m_;
    for (int i = 0; i < m_; ++i) tab_(i, kSlack + p) = 0.0;
    z_(kSlack + p) = 0.0;
    ++m_;
    double* row = &tab_(r, 0);
    for (int j = 0; j < n_; ++j) row[j] = a[j];
    for (int j = kSlack; j < kSlack + m_; ++j) row[j] = 0.0;
    row[kSlack + p] = 1.0;
    row[kRhs] = rhs;
    for (int i = 0; i < r; ++i)
      if (basis_[i] < kSlack && row[basis_[i]] != 0.0) combine(row, &tab_(i, 0), row[basis_[i]]);
    basis_[r] = kSlack + p;
    return true;
  }

  // The column a (one entry per current row) with objective coefficient c, nonbasic: B⁻¹a from the
  // slack block, its reduced cost y·a − c. False, and nothing changed, at capacity.
  bool add_column(const double* a, double c) {
    if (n_ >= MaxCols) return false;
    const int j = n_;
    double zc = -c;
    for (int p = 0; p < m_; ++p) zc += z_(kSlack + p) * a[p];
    for (int i = 0; i < m_; ++i) {
      double s = 0.0;
      const double* inv = &tab_(i, kSlack);
      for (int p = 0; p < m_; ++p) s += inv[p] * a[p];
      tab_(i, j) = s;
    }
    z_(j) = zc;
    ++n_;
    return true;
  }

  // Drops the row whose slack is basic with the largest value (the least binding). Returns the row
  // index p removed (the last row's slack, and so its data, now stands at p), or −1 if none can go.
  int evict_row() {
    int r = -1;
    for (int i = 0; i < m_; ++i)
      if (basis_[i] >= kSlack && (r < 0 || tab_(i, kRhs) > tab_(r, kRhs))) r = i;
    if (r < 0) return -1;
    const int p = basis_[r] - kSlack, last = m_ - 1;
    // Remove the tableau row r (its basic slack appears in no other row) ...
    if (r != last) {
      for (int j = 0; j < n_; ++j) tab_(r, j) = tab_(last, j);
      for (int j = kSlack; j < kSlack + m_; ++j) tab_(r, j) = tab_(last, j);
      tab_(r, kRhs) = tab_(last, kRhs);
      basis_[r] = basis_[last];
    }
    // ... and the slack column p: the last slack takes its place.
    for (int i = 0; i < last; ++i) tab_(i, kSlack + p) = tab_(i, kSlack + last);
    z_(kSlack + p) = z_(kSlack + last);
    for (int i = 0; i < last; ++i)
      if (basis_[i] == kSlack + last) basis_[i] = kSlack + p;
    m_ = last;
    return p;
  }

  // Drops the nonbasic column with the largest reduced cost. Returns the column c removed (the last
  // column now stands at c), or −1 if every column is basic.
  int evict_column() {
    int c = -1;
    for (int j = 0; j < n_; ++j)
      if (!is_basic(j) && (c < 0 || z_(j) > z_(c))) c = j;
    if (c < 0) return -1;
    const int last = n_ - 1;
    for (int i = 0; i < m_; ++i) tab_(i, c) = tab_(i, last);
    z_(c) = z_(last);
    for (int i = 0; i < m_; ++i)
      if (basis_[i] == last) basis_[i] = c;
    n_ = last;
    return c;
  }

  // Primal simplex (Dantzig's rule, smallest ratio): true at an optimum, false when unbounded or
  // after `max_pivots`.
  bool solve_primal(int max_pivots) {
    for (int it = 0; it < max_pivots; ++it) {
      int c = -1;
      double best = -kEps;
      for (int k = 0; k < n_ + m_; ++k)
        if (z_(column(k)) < best) best = z_(column(k)), c = column(k);
      if (c < 0) return true;
      int r = -1;
      double ratio = 0.0;
      for (int i = 0; i < m_; ++i)
        if (tab_(i, c) > kEps && (r < 0 || tab_(i, kRhs) / tab_(i, c) < ratio))
          r = i, ratio = tab_(i, kRhs) / tab_(i, c);
      if (r < 0) return false;  // unbounded
      pivot(r, c);
    }
    return false;
  }

  // Dual simplex (the most negative basic value leaves): true when primal feasible again, false
  // when the LP is infeasible or after `max_pivots`.
  bool solve_dual(int max_pivots) {
    for (int it = 0; it < max_pivots; ++it) {
      int r = -1;
      for (int i = 0; i < m_; ++i)
        if (tab_(i, kRhs) < -kEps && (r < 0 || tab_(i, kRhs) < tab_(r, kRhs))) r = i;
      if (r < 0) return true;
      int c = -1;
      double ratio = 0.0;
      for (int k = 0; k < n_ + m_; ++k) {
        const int j = column(k);
        const double a = tab_(r, j);
        if (a < -kEps && (c < 0 || z_(j) / -a < ratio)) c = j, ratio = z_(j) / -a;
      }
      if (c < 0) return false;  // primal infeasible
      pivot(r, c);
    }
    return false;
  }

 private:
  int column(int k) const { return k < n_ ? k : kSlack + (k - n_); }  // k ∈ [0, n + m)
  // dst −= f · src over the columns in use (dst, src: rows of the tableau or z).
  void combine(double* dst, const double* src, double f) const {
    for (int j = 0; j < n_; ++j) dst[j] -= f * src[j];
    for (int j = kSlack; j < kSlack + m_; ++j) dst[j] -= f * src[j];
    dst[kRhs] -= f * src[kRhs];
  }
  // A Gauss-Jordan pivot as rank-1 updates of the used blocks, row by row (rows whose multiplier
  // is zero skipped; per-row loops measured cheaper than Eigen's outer product on these short rows).
  void pivot(int r, int c) {
    const double inv = 1.0 / tab_(r, c);
    tab_.row(r).head(n_) *= inv;
    tab_.row(r).segment(kSlack, m_) *= inv;
    tab_(r, kRhs) *= inv;
    Eigen::Matrix<double, MaxRows, 1> f = tab_.col(c);
    f(r) = 0.0;
    const Eigen::Matrix<double, 1, kWidth> row = tab_.row(r);
    const double* src = row.data();
    for (int i = 0; i < m_; ++i) {
      const double fi = f(i);
      if (fi == 0.0) continue;
      double* dst = &tab_(i, 0);
      for (int j = 0; j < n_; ++j) dst[j] -= fi * src[j];
      for (int j = kSlack; j < kSlack + m_; ++j) dst[j] -= fi * src[j];
      dst[kRhs] -= fi * src[kRhs];
    }
    const double zc = z_(c);
    z_.head(n_) -= zc * row.head(n_);
    z_.segment(kSlack, m_) -= zc * row.segment(kSlack, m_);
    z_(kRhs) -= zc * row(kRhs);
    basis_[r] = c;
  }

  Eigen::Matrix<double, MaxRows, kWidth, Eigen::RowMajor> tab_;
  Eigen::Matrix<double, 1, kWidth> z_ = Eigen::Matrix<double, 1, kWidth>::Zero();
  int basis_[MaxRows] = {};
  int m_ = 0, n_ = 0;
};

}  // namespace cdpr
