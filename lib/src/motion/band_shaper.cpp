// The band shaper at the limit of positive impulses: a double oracle over a small LP (see
// cdpr/motion/band_shaper.hpp for the method and why).
//
// For a duration T the residual of impulses A_j ≥ 0 at t_j ∈ [0, T] (eq. 69 with damping, referred
// to T) is V(ω) = Σ A_j e^{−ζω(T − t_j)} e^{iω_d t_j}, linear in A. Its projection on a direction θ,
// c(t; ω, θ) = e^{−ζω(T − t)} cos(ω_d t − θ), is the payoff of the game: the shaper (a mixture of
// times) minimises, the cuts (a mixture of (ω, θ)) maximise; the game value is the least worst
// residual at T. Over the finite times and cuts found so far the game is the LP
//   max Σx  s.t.  (c + K) x ≤ 1,  x ≥ 0     (K = 2: every entry in [1, 3]; value = 1/Σx − K)
// whose origin is feasible (no phase 1): A = x/Σx, and the duals y (the slack columns' reduced
// costs) give the cut mixture. A new cut is a new row (the basis stays dual feasible: dual
// simplex), a new time a new column (primal feasible: primal simplex).
#include "cdpr/motion/band_shaper.hpp"

#include <cmath>
#include <complex>

#include <Eigen/Core>

#include "cdpr/capacity.hpp"
#include "cdpr/solver/dense_simplex.hpp"

namespace cdpr {
namespace {

using Complex = std::complex<double>;

constexpr double kTwoPi = 2.0 * kPi;
constexpr int kMaxCuts = 40;         // LP rows: the cuts (ω, θ) held at once
constexpr int kMaxTimes = 48;        // LP columns: the impulse times held at once
constexpr double kShift = 2.0;       // K: payoff entries c + K in [1, 3]
constexpr double kScanPhase = 0.25;  // rad of phase change per scan step (Newton refines the peaks)
constexpr int kMaxScan = 640;        // scan points (ratio 10, T = 12 / f_min fits)
constexpr int kMaxReplies = 4;       // cuts, or times, added per oracle round
constexpr int kMaxRounds = 80;       // oracle rounds per duration
constexpr int kMaxDurations = 40;    // durations per design
constexpr int kMaxPivots = 400;      // per simplex call
constexpr double kEps = 1e-9;        // pivot and reduced-cost threshold
constexpr double kBracket = 4e-3;    // relative width at which the duration search stops
constexpr double kFirstStep = 0.03;  // relative step from the first guess (doubles until bracketed)
constexpr double kMinGain = 1e-9;    // a cut or time that moves the LP less is not added (degenerate)
constexpr double kMargin = 2e-4;     // design tolerance V_tol (1 − kMargin): the dense check's room

struct Problem {
  double w_min = 0, w_max = 0, zeta = 0, root = 1;  // ω band (rad/s), ζ, √(1 − ζ²)
  double tol = 0;                                   // design tolerance
};

struct Cut {
  double w = 0, theta = 0;  // ω (rad/s) and the direction of the projection
};

// The payoff c(t; ω, θ) at duration T.
double payoff(const Problem& p, const Cut& c, double t, double T) {
  const double c_undamped = std::cos(p.root * c.w * t - c.theta);
  return p.zeta == 0.0 ? c_undamped : std::exp(-p.zeta * c.w * (T - t)) * c_undamped;
}

// A peak of a scan: where (ω or t), the value there, and (for frequencies) the phase of V.
struct Peak {
  double at = 0, value = 0, theta = 0;
};

// Keeps the `kMaxReplies` most extreme peaks (largest when `largest`), sorted.
struct PeakList {
  Peak p[kMaxReplies];
  int count = 0;
  void offer(const Peak& q, bool largest) {
    int k = count < kMaxReplies ? count++ : kMaxReplies;
    if (k == kMaxReplies) {
      const bool better = largest ? q.value > p[k - 1].value : q.value < p[k - 1].value;
      if (!better) return;
      --k;
    }
    while (k > 0 && (largest ? q.value > p[k - 1].value : q.value < p[k - 1].value)) {
      p[k] = p[k - 1];
      --k;
    }
    p[k] = q;
  }
};

// The LP of the game (solver/dense_simplex.hpp): rows the cuts, columns the impulse times, and
// beside them what the band shaper needs of each: the cuts (ω, θ), the times, and the payoffs.
struct Lp {
  DenseSimplex<kMaxCuts, kMaxTimes> lp;
  Cut cuts[kMaxCuts];
  double times[kMaxTimes] = {};
  // The payoffs c(t_j; cut p) at T, each computed once when its cut or time enters: the basis
  // products of `read` take them from here.
  Eigen::Matrix<double, kMaxCuts, kMaxTimes, Eigen::RowMajor> pay;
  double T = 1.0;
  const Problem* pb = nullptr;

  int m() const { return lp.rows(); }
  int n() const { return lp.cols(); }
  bool primal() { return lp.solve_primal(kMaxPivots); }
  bool dual() { return lp.solve_dual(kMaxPivots); }
  // A new row (cut) with its slack basic: (c + K) x ≤ 1.
  void add_cut(const Cut& cut) {
    const int p = m();
    double row[kMaxTimes];
    for (int j = 0; j < n(); ++j) row[j] = kShift + (pay(p, j) = payoff(*pb, cut, times[j], T));
    cuts[p] = cut;
    lp.add_row(row, 1.0);
  }
  // A new column (time), objective coefficient 1 (max Σx).
  void add_time(double t) {
    const int j = n();
    double a[kMaxCuts];
    for (int p = 0; p < m(); ++p) a[p] = kShift + (pay(p, j) = payoff(*pb, cuts[p], t, T));
    times[j] = t;
    lp.add_column(a, 1.0);
  }
  // Drops the least binding cut (its slack basic and largest); false if none. The last cut takes
  // its place, as the last row takes its place in the tableau.
  bool evict_cut() {
    const int last = m() - 1, p = lp.evict_row();
    if (p < 0) return false;
    cuts[p] = cuts[last];
    pay.row(p).head(n()) = pay.row(last).head(n());
    return true;
  }
  // Drops the nonbasic time with the largest reduced cost; false if every time is basic.
  bool evict_time() {
    const int last = n() - 1, c = lp.evict_column();
    if (c < 0) return false;
    times[c] = times[last];
    pay.col(c).head(m()) = pay.col(last).head(m());
    return true;
  }
  void rebuild(double T_new, bool keep_all = false);
  bool has_cut(const Cut& c) const {
    for (int p = 0; p < m(); ++p)
      if (std::fabs(cuts[p].w - c.w) <= 1e-9 * c.w &&
          std::fabs(std::remainder(cuts[p].theta - c.theta, kTwoPi)) <= 1e-9)
        return true;
    return false;
  }
};

// The LP at a new duration from the times in the support (scaled with T) and the binding cuts
// of the last solution (or all of them: a fresh tableau at the same T, when rounding has worn the
// old one), from the slack basis (the payoffs all change with T).
void Lp::rebuild(double T_new, bool keep_all) {
  Cut keep_cuts[kMaxCuts];
  double keep_times[kMaxTimes];
  int kc = 0, kt = 0;
  for (int p = 0; p < m(); ++p)
    if (keep_all || lp.dual(p) > kEps) keep_cuts[kc++] = cuts[p];
  for (int j = 0; j < n(); ++j)
    if (keep_all || lp.is_basic(j)) keep_times[kt++] = times[j] * (T_new / T);
  if (kt < 2) {  // a first duration: the ends and two inner times
    kt = 0;
    for (int k = 0; k < 4; ++k) keep_times[kt++] = T_new * k / 3.0;
  }
  T = T_new;
  lp.clear();
  for (int p = 0; p < kc; ++p) add_cut(keep_cuts[p]);
  for (int j = 0; j < kt; ++j) add_time(keep_times[j]);
  primal();
}

// The solution read back from the tableau, cleaned by one step of iterative refinement against
// the basis itself (from the cached payoffs, the tableau's slack block as B⁻¹): the impulses A
// (times, amplitudes), the cut mixture q, the LP value. Why not a fresh LU of the basis each round:
// it cost a third of the design, and the refinement squares the tableau's error, which is what
// the LU removed.
struct Solution {
  int count = 0;
  double t[kMaxCuts] = {}, a[kMaxCuts] = {};
  double q[kMaxCuts] = {};  // per cut
  double value = 1.0;
  bool worn = false;  // the tableau no longer agrees with its basis
};

void read(const Lp& L, Solution& s) {
  const auto& lp = L.lp;
  const int m = L.m(), n = L.n();
  s.count = 0;
  if (m == 0) {  // no cut yet: equal impulses at the times held
    for (int j = 0; j < n; ++j) s.t[s.count] = L.times[j], s.a[s.count++] = 1.0 / n;
    s.value = -1.0;  // every cut is new
    return;
  }
  constexpr int kSlack = DenseSimplex<kMaxCuts, kMaxTimes>::kSlack;
  // B's column r: the payoffs (+ K) of its basic time, or the unit vector of its basic slack.
  double x[kMaxCuts], y[kMaxCuts], rx[kMaxCuts], ry[kMaxCuts];
  for (int r = 0; r < m; ++r) x[r] = lp.value(r), rx[r] = 1.0;
  for (int p = 0; p < m; ++p) y[p] = lp.dual(p);
  for (int r = 0; r < m; ++r) {  // rx = 1 − B x, ry = c_B − Bᵀ y
    const int c = lp.basis(r);
    if (c >= kSlack) {
      rx[c - kSlack] -= x[r];
      ry[r] = -y[c - kSlack];
      continue;
    }
    double d = 1.0;
    for (int p = 0; p < m; ++p) {
      const double b = kShift + L.pay(p, c);
      rx[p] -= b * x[r];
      d -= b * y[p];
    }
    ry[r] = d;
  }
  for (int i = 0; i < m; ++i) {  // x += B⁻¹ rx, y += B⁻ᵀ ry
    const double* inv = lp.inverse_row(i);
    double dx = 0.0;
    for (int p = 0; p < m; ++p) dx += inv[p] * rx[p], y[p] += inv[p] * ry[i];
    x[i] += dx;
  }
  double sx = 0.0, sy = 0.0;
  for (int r = 0; r < m; ++r)
    if (lp.basis(r) < kSlack && x[r] > 0.0) {
      s.t[s.count] = L.times[lp.basis(r)];
      s.a[s.count++] = x[r];
      sx += x[r];
    }
  for (int p = 0; p < m; ++p) {
    s.q[p] = y[p] > 0.0 ? y[p] : 0.0;
    sy += s.q[p];
  }
  for (int k = 0; k < s.count; ++k) s.a[k] /= sx;
  for (int p = 0; p < m; ++p) s.q[p] = sy > 0.0 ? s.q[p] / sy : 0.0;
  s.value = sx > 0.0 ? 1.0 / sx - kShift : 1.0;
  // The tableau's objective is Σx too: a disagreement means its rounding has worn it (more than
  // one refinement step can clean).
  s.worn = !(std::fabs(lp.objective() - sx) <= 1e-7 * sx) || !(sx > 0.0);
}

int scan_points(double phase_span, double phase_step) {
  const int g = static_cast<int>(std::ceil(phase_span / phase_step)) + 1;
  return g < 3 ? 3 : (g > kMaxScan ? kMaxScan : g);
}

// e^z (one exp and one sincos: std::exp of a complex goes through the slower cexp; no exp for
// the undamped design, where every real part is 0).
Complex cexp(const Complex& z) {
  const double m = z.real() == 0.0 ? 1.0 : std::exp(z.real());
  return Complex(m * std::cos(z.imag()), m * std::sin(z.imag()));
}

// The vertex of the parabola through (−1, a), (0, b), (1, c), within [−1, 1].
double vertex(double a, double b, double c) {
  const double den = a - 2.0 * b + c;
  const double x = den != 0.0 ? 0.5 * (a - c) / den : 0.0;
  return x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x);
}

// The grid's local extrema (largest when `largest`), the kMaxReplies most extreme first: only
// those are refined.
void grid_extrema(const double* v, int g, double step, bool largest, PeakList& out) {
  out.count = 0;
  for (int j = 0; j < g; ++j) {
    const double s = largest ? 1.0 : -1.0;
    if ((j > 0 && s * v[j] < s * v[j - 1]) || (j + 1 < g && s * v[j] < s * v[j + 1])) continue;
    out.offer(Peak{j * step, v[j], 0.0}, largest);
  }
}

// V(ω) and its first two derivatives, for impulses (t, a) referred to T: V = Σ a e^{ω s},
// s = −ζ(T − t) + iω_d/ω t.
void residual_at(const Problem& p, const double* t, const double* a, int k, double T, double w, Complex* d) {
  d[0] = d[1] = d[2] = 0.0;
  for (int i = 0; i < k; ++i) {
    const Complex s(-p.zeta * (T - t[i]), p.root * t[i]);
    const Complex e = a[i] * cexp(w * s);
    d[0] += e;
    d[1] += s * e;
    d[2] += s * s * e;
  }
}

// The frequency reply: the largest residuals |V(ω)| over the band (a scan by recurrence, the
// largest interior peaks refined by Newton steps on |V|²), as cuts with θ = arg V. `upper`: the
// worst residual of the impulses as a shaper of their own duration (referred to the last impulse,
// which scales |V| by e^{ζω(T − t_last)}), over the scan and the refined peaks.
void frequency_reply(const Problem& p, const double* t, const double* a, int k, double T, double phase_step,
                     PeakList& peaks, double& upper) {
  double t_last = 0.0;
  for (int i = 0; i < k; ++i) t_last = t[i] > t_last ? t[i] : t_last;
  const double span = p.w_max - p.w_min;
  const int g = span > 0.0 ? scan_points(span * T, phase_step) : 1;
  const double dw = g > 1 ? span / (g - 1) : 0.0;
  double tr[kMaxCuts], ti[kMaxCuts], rr[kMaxCuts], ri[kMaxCuts];  // terms and their ratios
  for (int i = 0; i < k; ++i) {
    const Complex s(-p.zeta * (T - t[i]), p.root * t[i]);
    const Complex term = a[i] * cexp(p.w_min * s), ratio = cexp(dw * s);
    tr[i] = term.real(), ti[i] = term.imag(), rr[i] = ratio.real(), ri[i] = ratio.imag();
  }
  double mag[kMaxScan];
  const double drift = std::exp(p.zeta * dw * (T - t_last));
  double factor = std::exp(p.zeta * p.w_min * (T - t_last));
  for (int j = 0; j < g; ++j) {
    double vr = 0.0, vi = 0.0;
    for (int i = 0; i < k; ++i) {
      vr += tr[i], vi += ti[i];
      const double nr = tr[i] * rr[i] - ti[i] * ri[i];
      ti[i] = tr[i] * ri[i] + ti[i] * rr[i];
      tr[i] = nr;
    }
    mag[j] = std::sqrt(vr * vr + vi * vi) * factor;  // the shaper's own residual
    factor *= drift;
  }
  PeakList grid;
  grid_extrema(mag, g, dw, true, grid);
  upper = grid.count > 0 ? grid.p[0].value : 0.0;
  peaks.count = 0;
  for (int r = 0; r < grid.count; ++r) {
    const int j = static_cast<int>(std::lround(grid.p[r].at / (dw > 0.0 ? dw : 1.0)));
    double w = p.w_min + grid.p[r].at;
    Complex d[3];
    if (j > 0 && j + 1 < g) {  // interior: the parabola's vertex, then one Newton step on |V|²
      w += dw * vertex(mag[j - 1], mag[j], mag[j + 1]);
      residual_at(p, t, a, k, T, w, d);
      const double g1 = 2.0 * std::real(d[1] * std::conj(d[0]));
      const double g2 = 2.0 * std::real(d[2] * std::conj(d[0])) + 2.0 * std::norm(d[1]);
      const double step = g2 < 0.0 ? -g1 / g2 : 0.0;
      w = std::fmin(p.w_max, std::fmax(p.w_min, w + std::fmax(-dw, std::fmin(dw, step))));
    }
    residual_at(p, t, a, k, T, w, d);
    double value = std::abs(d[0]) * std::exp(p.zeta * w * (T - t_last));
    if (value < grid.p[r].value) {  // Newton went astray: keep the grid point
      w = p.w_min + grid.p[r].at;
      residual_at(p, t, a, k, T, w, d);
      value = grid.p[r].value;
    }
    upper = value > upper ? value : upper;
    // The cut is in the LP's terms (referred to T): its value is |V| there, without the factor.
    peaks.offer(Peak{w, std::abs(d[0]), std::arg(d[0])}, true);
  }
}

// h(t) = Σ q_p c(t; ω_p, θ_p) and its derivatives: c = Re(z e^{σ t}), σ = ζω + iω_d.
void mixture_at(const Lp& lp, const double* q, double t, double* h) {
  h[0] = h[1] = h[2] = 0.0;
  const Problem& p = *lp.pb;
  for (int c = 0; c < lp.m(); ++c) {
    if (q[c] <= 0.0) continue;
    const Cut& cut = lp.cuts[c];
    const Complex sigma(p.zeta * cut.w, p.root * cut.w);
    const Complex e = q[c] * cexp(Complex(-p.zeta * cut.w * lp.T, -cut.theta) + sigma * t);
    h[0] += std::real(e);
    h[1] += std::real(sigma * e);
    h[2] += std::real(sigma * sigma * e);
  }
}

// The time reply: the smallest values of the cut mixture's payoff over [0, T] (a scan by
// recurrence over the cuts in the mixture, the smallest interior minima refined by Newton).
// `lower`, the least, bounds the game value below.
void time_reply(const Lp& lp, const double* q, PeakList& peaks, double& lower) {
  const Problem& p = *lp.pb;
  const int g = scan_points(p.w_max * p.root * lp.T, kScanPhase);
  const double dt = lp.T / (g - 1);
  double tr[kMaxCuts], ti[kMaxCuts], rr[kMaxCuts], ri[kMaxCuts];  // terms and their ratios
  int active = 0;
  for (int c = 0; c < lp.m(); ++c) {
    if (q[c] <= 0.0) continue;
    const Cut& cut = lp.cuts[c];
    const Complex sigma(p.zeta * cut.w, p.root * cut.w);
    const Complex term = q[c] * cexp(Complex(-p.zeta * cut.w * lp.T, -cut.theta)), ratio = cexp(sigma * dt);
    tr[active] = term.real(), ti[active] = term.imag(), rr[active] = ratio.real(), ri[active++] = ratio.imag();
  }
  double h[kMaxScan];
  for (int j = 0; j < g; ++j) {
    double sum = 0.0;
    for (int c = 0; c < active; ++c) {
      sum += tr[c];
      const double nr = tr[c] * rr[c] - ti[c] * ri[c];
      ti[c] = tr[c] * ri[c] + ti[c] * rr[c];
      tr[c] = nr;
    }
    h[j] = sum;
  }
  PeakList grid;
  grid_extrema(h, g, dt, false, grid);
  lower = grid.count > 0 ? grid.p[0].value : 0.0;
  peaks.count = 0;
  for (int r = 0; r < grid.count; ++r) {
    const int j = static_cast<int>(std::lround(grid.p[r].at / dt));
    double t = grid.p[r].at, d[3];
    if (j > 0 && j + 1 < g) {  // interior: the parabola's vertex, then one Newton step
      t += dt * vertex(h[j - 1], h[j], h[j + 1]);
      mixture_at(lp, q, t, d);
      const double step = d[2] > 0.0 ? -d[1] / d[2] : 0.0;
      t = std::fmin(lp.T, std::fmax(0.0, t + std::fmax(-dt, std::fmin(dt, step))));
    }
    mixture_at(lp, q, t, d);
    Peak best{t, d[0], 0.0};
    if (best.value > grid.p[r].value) best = grid.p[r];
    lower = best.value < lower ? best.value : lower;
    peaks.offer(best, false);
  }
}

// Builds the shaper of a solution: impulses sorted, merged, shifted to t_1 = 0, ΣA = 1. False
// when it holds more impulses than an InputShaper can.
bool to_shaper(const Solution& sol, InputShaper& out) {
  int order[kMaxCuts];
  for (int k = 0; k < sol.count; ++k) order[k] = k;
  for (int k = 1; k < sol.count; ++k)  // insertion sort by time (≤ kMaxCuts entries)
    for (int i = k; i > 0 && sol.t[order[i]] < sol.t[order[i - 1]]; --i) {
      const int tmp = order[i];
      order[i] = order[i - 1];
      order[i - 1] = tmp;
    }
  InputShaper s;
  double sum = 0.0;
  for (int k = 0; k < sol.count; ++k) {
    const double t = sol.t[order[k]], a = sol.a[order[k]];
    if (!(a > 1e-12)) continue;
    if (s.count > 0 && t - s.impulses[s.count - 1].t <= 1e-9) {
      s.impulses[s.count - 1].a += a;  // the same time twice
    } else {
      if (s.count == kMaxImpulses) return false;
      s.impulses[s.count++] = Impulse{t, a};
    }
    sum += a;
  }
  if (s.count == 0) return false;
  const double t0 = s.impulses[0].t;
  for (int k = 0; k < s.count; ++k) s.impulses[k].t -= t0, s.impulses[k].a /= sum;
  s.impulses[0].t = 0.0;
  out = s;
  return true;
}

// The worst residual of a shaper over the band on a scan 8 times as fine as the design's, every
// peak refined: what the design promises, checked independently of the LP.
double checked_worst(const Problem& p, const InputShaper& s) {
  double t[kMaxImpulses], a[kMaxImpulses];
  for (int i = 0; i < s.count; ++i) t[i] = s.impulses[i].t, a[i] = s.impulses[i].a;
  PeakList peaks;
  double upper = 0.0;
  frequency_reply(p, t, a, s.count, s.duration(), 0.125 * kScanPhase, peaks, upper);
  return upper;
}

enum class Verdict { kFeasible, kInfeasible };

struct Outcome {
  Verdict verdict = Verdict::kInfeasible;
  double lower = 0.0, upper = 1.0;  // bounds on the least worst residual at this duration
  bool certified = false;           // infeasible by the dual bound (lower > tol)
};

// One duration: oracle rounds until the shaper meets the tolerance (feasible, `shaper` set) or
// the cut mixture proves that none can (infeasible, certified), or the bounds meet or the rounds
// run out (infeasible, not certified).
Outcome evaluate(Lp& lp, double T, InputShaper& shaper, int& rounds) {
  const Problem& p = *lp.pb;
  lp.rebuild(T);
  Outcome out;
  Solution sol;
  for (int round = 0; round < kMaxRounds; ++round, ++rounds) {
    read(lp, sol);
    if (sol.worn) {
      lp.rebuild(lp.T, true);
      read(lp, sol);
      if (sol.worn) return out;  // the cuts held are degenerate: give up on this duration
    }
    PeakList cuts, times;
    double upper = 0.0, lower = -1.0;
    frequency_reply(p, sol.t, sol.a, sol.count, lp.T, kScanPhase, cuts, upper);
    if (lp.m() > 0) time_reply(lp, sol.q, times, lower);
    out.upper = upper;
    out.lower = lower > out.lower ? lower : out.lower;
    // Near the tolerance a coarse scan can miss a peak: look again, finer, before deciding.
    if (upper <= p.tol) frequency_reply(p, sol.t, sol.a, sol.count, lp.T, 0.25 * kScanPhase, cuts, upper);
    if (upper <= p.tol && to_shaper(sol, shaper)) {
      out.verdict = Verdict::kFeasible;
      return out;
    }
    if (lower > p.tol) {
      out.certified = true;
      return out;
    }
    if (upper - lower <= 1e-7 * p.tol) return out;  // converged above the tolerance
    int added = 0;
    for (int k = 0; k < cuts.count; ++k) {
      const Cut cut{cuts.p[k].at, cuts.p[k].theta};
      if (!(cuts.p[k].value > sol.value + kMinGain) || lp.has_cut(cut)) continue;
      if (lp.m() == kMaxCuts && !lp.evict_cut()) break;
      lp.add_cut(cut);
      ++added;
    }
    lp.dual();
    for (int k = 0; k < times.count; ++k) {
      if (!(times.p[k].value < sol.value - kMinGain)) continue;
      if (lp.n() == kMaxTimes && !lp.evict_time()) break;
      lp.add_time(times.p[k].at);
      ++added;
    }
    lp.primal();
    if (added == 0) return out;  // nothing to add: the LP has converged on what the scans see
  }
  return out;
}

// The first duration tried: a fit of the shortest T·f_min to designs over ratios 1.2-10,
// tolerances 2-10 % and dampings 0-0.1 (log T f_min, quadratic in log ratio and log 1/V_tol,
// linear in ζ; within 2.5 % rms, 10 % at worst), its constant raised by 2 % (−1.3851 + ln 1.02): a
// first duration just short of the shortest is the costliest to decide, one just long of it is
// cheap. Outside that range it only starts the bracket.
double first_guess(double f_min, double f_max, double zeta, double v_tol) {
  const double L = std::fmin(std::log(f_max / f_min), std::log(10.0));
  const double u = std::fmin(std::fmax(std::log(1.0 / v_tol), std::log(10.0)), std::log(50.0));
  const double z = std::fmin(zeta, 0.1);
  const double log_tf = -1.3653 + L * (0.4273 - 0.1198 * L + 0.0156 * u) + u * (0.4652 - 0.0368 * u) +
                        z * (-0.7666 - 0.5591 * L + 0.0578 * u);
  return std::exp(log_tf) / f_min;
}

}  // namespace

Status band_shaper(double f_min, double f_max, double zeta, double v_tol, InputShaper& out, BandShaperReport* report) {
  if (!std::isfinite(f_min) || !std::isfinite(f_max) || !std::isfinite(zeta) || !std::isfinite(v_tol))
    return Status::kNotFinite;
  if (!(f_min > 0.0) || !(f_max >= f_min) || !(zeta >= 0.0 && zeta < 1.0) || !(v_tol > 0.0 && v_tol < 1.0))
    return Status::kInvalidArgument;
  Problem p;
  p.w_min = kTwoPi * f_min;
  p.w_max = kTwoPi * f_max;
  p.zeta = zeta;
  p.root = std::sqrt(1.0 - zeta * zeta);
  p.tol = v_tol * (1.0 - kMargin);
  Lp lp;
  lp.pb = &p;
  BandShaperReport rep;
  // The shortest duration: a bracket by geometric steps from a first guess, then regula falsi
  // (Illinois) on the bounds minus the tolerance, each end kept by its verdict.
  double lo = 0.0, hi = 0.0, g_lo = 1.0 - p.tol, g_hi = 0.0, T = first_guess(f_min, f_max, zeta, v_tol);
  double step = kFirstStep;
  int side = 0;
  InputShaper best, trial;
  for (int e = 0; e < kMaxDurations; ++e) {
    const Outcome o = evaluate(lp, T, trial, rep.iterations);
    ++rep.durations;
    // The root function's estimate at T: the certified bound on the decided side (the upper bound
    // where feasible, the lower bound where proven infeasible), else the middle of the bounds.
    const double g = (o.verdict == Verdict::kFeasible ? o.upper
                      : o.certified                   ? o.lower
                                                      : 0.5 * (o.lower + o.upper)) -
                     p.tol;
    if (o.verdict == Verdict::kFeasible) {
      hi = T, g_hi = g < 0.0 ? g : -1e-12, best = trial;
      if (side == 1) g_lo *= 0.5;
      side = 1;
    } else {
      lo = T, g_lo = g > 0.0 ? g : 1e-12;
      if (o.certified) rep.lower_bound = T;
      if (side == -1) g_hi *= 0.5;
      side = -1;
    }
    if (hi == 0.0 || lo == 0.0) {  // not bracketed yet: a step twice the last, the same way
      if (hi == 0.0 && T > 12.0 / f_min) break;
      T = hi == 0.0 ? T * (1.0 + step) : T / (1.0 + step);
      step *= 2.0;
      continue;
    }
    if (hi / lo - 1.0 <= kBracket) break;
    T = hi - g_hi * (hi - lo) / (g_hi - g_lo);
    const double guard = 0.05 * (hi - lo);
    T = T < lo + guard ? lo + guard : (T > hi - guard ? hi - guard : T);
  }
  if (hi == 0.0) return Status::kNoConvergence;
  const Status st = validate_shaper(best);
  if (st != Status::kOk) return st;
  rep.max_residual = checked_worst(p, best);
  if (!(rep.max_residual <= v_tol)) return Status::kNoConvergence;  // cannot happen: the design kept a margin
  out = best;
  if (report) *report = rep;
  return Status::kOk;
}

}  // namespace cdpr
