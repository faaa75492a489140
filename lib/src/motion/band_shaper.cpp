// The band shaper: the shortest positive shaper, among symmetric uniformly spaced families of 3, 4
// and 5 impulses (damping-weighted), whose residual vibration (eq. 69 with damping) stays ≤ V_tol over
// a whole frequency band; for a band too wide for one family, sub-band shapers convolved.
//
// Cost (it runs once per plan, and should be cheap enough to re-plan on the device):
//  - the residual of impulses at t_i = iΔ is |G(ω) Σ A_i w(ω)^i| with w = e^{(ζ + i√(1−ζ²))ωΔ} and
//    G = e^{−ζω(k−1)Δ}: both exponents are linear in ω, so over a uniform frequency grid each is the
//    previous one times a constant: no trigonometric call per frequency (phasors());
//  - the residual is quasi-convex in a family's amplitude parameter (a norm of an affine function
//    over a positive affine normalisation): golden section, warm-started between nearby durations;
//  - the shortest feasible duration by a scan for a bracket, then a safeguarded secant (Illinois).
#include <cmath>

#include "cdpr/capacity.hpp"
#include "cdpr/motion/input_shaper.hpp"

namespace cdpr {
namespace {

constexpr double kTwoPi = 2.0 * kPi;
constexpr int kGrid = 16;          // design grid over the band (the dense check guards it)
constexpr int kCheckGrid = 256;    // verification grid
constexpr int kScanSteps = 24;     // duration scan for the first feasible bracket (a family's
                                   // feasible durations can be a narrow window: keep it fine)
constexpr int kRootSteps = 30;     // Illinois iterations (stops at 1e-4 relative: 0.1 ms on 1 s)
constexpr int kGoldenWide = 18;    // golden-section evaluations over the whole amplitude range
constexpr int kGoldenNarrow = 12;  // ... in a warm-started bracket
constexpr double kNarrow = 0.04;   // half-width of that bracket (root finding: nearby durations)
constexpr double kFollow = 0.1;    // half-width while scanning (the next duration on the scan)
constexpr int kMaxFamily = 5;
constexpr int kMaxSubBands = 3;

struct Phasors {
  int impulses = 0, count = 0;
  double re[kCheckGrid][kMaxFamily];
  double im[kCheckGrid][kMaxFamily];
};

// The terms A_i-free of the residual at `count` frequencies uniformly over [f_min, f_max]:
// p[j][i] = G(ω_j) w(ω_j)^i, by recurrence in j and in i.
void phasors(double f_min, double f_max, double zeta, double spacing, int k, int count, Phasors& p) {
  p.impulses = k;
  p.count = count;
  const double s = std::sqrt(1.0 - zeta * zeta);
  const double w0 = kTwoPi * f_min, dw = count > 1 ? kTwoPi * (f_max - f_min) / (count - 1) : 0.0;
  // w(ω_0), and the ratio q = w(ω_{j+1}) / w(ω_j); the same for G.
  const double m0 = std::exp(zeta * w0 * spacing), mq = std::exp(zeta * dw * spacing);
  double wr = m0 * std::cos(s * w0 * spacing), wi = m0 * std::sin(s * w0 * spacing);
  const double qr = mq * std::cos(s * dw * spacing), qi = mq * std::sin(s * dw * spacing);
  double g = std::exp(-zeta * w0 * spacing * (k - 1));
  const double gq = std::exp(-zeta * dw * spacing * (k - 1));
  for (int j = 0; j < count; ++j) {
    double pr = g, pi = 0.0;
    for (int i = 0; i < k; ++i) {
      p.re[j][i] = pr;
      p.im[j][i] = pi;
      const double nr = pr * wr - pi * wi;
      pi = pr * wi + pi * wr;
      pr = nr;
    }
    const double nr = wr * qr - wi * qi;
    wi = wr * qi + wi * qr;
    wr = nr;
    g *= gq;
  }
}

// Symmetric amplitudes of the family (k = 3: [a, 1−2a, a]; 4: [a, ½−a, ½−a, a];
// 5: [a, b, 1−2a−2b, b, a]) weighted by e^(−ζ ω_c t_i) (`step` = e^(−ζ ω_c Δ)) and normalised; 0 when
// one is not positive.
int family_amplitudes(int k, double a, double b, double step, double* A) {
  if (k == 3) { A[0] = a; A[1] = 1 - 2 * a; A[2] = a; }
  if (k == 4) { A[0] = a; A[1] = 0.5 - a; A[2] = 0.5 - a; A[3] = a; }
  if (k == 5) { A[0] = a; A[1] = b; A[2] = 1 - 2 * a - 2 * b; A[3] = b; A[4] = a; }
  double sum = 0.0;
  double weight = 1.0;
  for (int i = 0; i < k; ++i) {
    if (!(A[i] > 0.0)) return 0;
    A[i] *= weight;
    weight *= step;
    sum += A[i];
  }
  for (int i = 0; i < k; ++i) A[i] /= sum;
  return k;
}

double worst_on(const Phasors& p, const double* A) {
  double worst = 0.0;
  for (int j = 0; j < p.count; ++j) {
    double re = 0.0, im = 0.0;
    for (int i = 0; i < p.impulses; ++i) {
      re += A[i] * p.re[j][i];
      im += A[i] * p.im[j][i];
    }
    const double r2 = re * re + im * im;
    worst = r2 > worst ? r2 : worst;
  }
  return std::sqrt(worst);
}

// One family's search at fixed spacing: the amplitudes that minimise the worst residual on the
// design grid, by golden section on a (and on b for five impulses, alternating), starting from
// (a, b) within ±kNarrow when `warm`, else over the whole range.
struct Family {
  int k = 4;
  double f_min = 0, f_max = 0, zeta = 0, wc = 0;
  double a = 0.25, b = 0.25;  // the last optimum
  double step = 1.0;          // e^(−ζ ω_c Δ) at the current spacing
  Phasors grid;

  double cost(double, double a_, double b_) const {
    double A[kMaxFamily];
    return family_amplitudes(k, a_, b_, step, A) ? worst_on(grid, A) : 1e9;
  }
  double golden(double spacing, bool on_a, double lo, double hi, int steps) {
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double c1 = on_a ? cost(spacing, x1, b) : cost(spacing, a, x1);
    double c2 = on_a ? cost(spacing, x2, b) : cost(spacing, a, x2);
    for (int it = 0; it < steps; ++it) {
      if (c1 < c2) {
        hi = x2; x2 = x1; c2 = c1; x1 = hi - g * (hi - lo);
        c1 = on_a ? cost(spacing, x1, b) : cost(spacing, a, x1);
      } else {
        lo = x1; x1 = x2; c1 = c2; x2 = lo + g * (hi - lo);
        c2 = on_a ? cost(spacing, x2, b) : cost(spacing, a, x2);
      }
    }
    const double x = c1 < c2 ? x1 : x2;
    (on_a ? a : b) = x;
    return c1 < c2 ? c1 : c2;
  }
  // The best worst-case residual at this duration; `width` > 0: within ±width of the last optimum.
  double best(double duration, double width) {
    const bool warm = width > 0.0;
    const double spacing = duration / (k - 1);
    phasors(f_min, f_max, zeta, spacing, k, kGrid, grid);
    step = std::exp(-zeta * wc * spacing);
    const int steps = warm ? kGoldenNarrow : kGoldenWide;
    auto range = [&](double centre, double top, double& lo, double& hi) {
      lo = warm ? centre - width : 0.0;
      hi = warm ? centre + width : top;
      if (lo < 0.0) lo = 0.0;
      if (hi > top) hi = top;
    };
    double lo, hi, c;
    if (k != 5) {
      range(a, 0.5, lo, hi);
      return golden(spacing, true, lo, hi, steps);
    }
    if (!warm) { a = 0.1; b = 0.25; }
    c = 1e9;
    for (int sweep = 0; sweep < 2; ++sweep) {
      range(a, 0.5 - b, lo, hi);
      golden(spacing, true, lo, hi, steps);
      range(b, 0.5 - a, lo, hi);
      c = golden(spacing, false, lo, hi, steps);
    }
    return c;
  }
  bool build(double duration, InputShaper& s) const {
    const double spacing = duration / (k - 1);
    double A[kMaxFamily];
    if (!family_amplitudes(k, a, b, std::exp(-zeta * wc * spacing), A)) return false;
    s.count = k;
    for (int i = 0; i < k; ++i) s.impulses[i] = Impulse{i * spacing, A[i]};
    return validate_shaper(s) == Status::kOk;
  }
};

// The worst residual of any shaper on the dense grid (impulses not necessarily uniform: one sincos
// and one exp per impulse, then the same recurrence in frequency for each).
double dense_worst(const InputShaper& s, double f_min, double f_max, double zeta) {
  const double root = std::sqrt(1.0 - zeta * zeta);
  const double w0 = kTwoPi * f_min, dw = kTwoPi * (f_max - f_min) / (kCheckGrid - 1);
  const double tk = s.duration();
  double re[kMaxImpulses], im[kMaxImpulses], qr[kMaxImpulses], qi[kMaxImpulses];
  for (int i = 0; i < s.count; ++i) {
    // term_i(ω) = A_i e^{−ζω(t_k − t_i)} e^{iω_d t_i}: magnitude and phase linear in ω.
    const double t = s.impulses[i].t, decay = -zeta * (tk - t);
    const double m0 = s.impulses[i].a * std::exp(decay * w0), mq = std::exp(decay * dw);
    re[i] = m0 * std::cos(root * w0 * t);
    im[i] = m0 * std::sin(root * w0 * t);
    qr[i] = mq * std::cos(root * dw * t);
    qi[i] = mq * std::sin(root * dw * t);
  }
  double worst = 0.0;
  for (int j = 0; j < kCheckGrid; ++j) {
    double sr = 0.0, si = 0.0;
    for (int i = 0; i < s.count; ++i) {
      sr += re[i];
      si += im[i];
      const double nr = re[i] * qr[i] - im[i] * qi[i];
      im[i] = re[i] * qi[i] + im[i] * qr[i];
      re[i] = nr;
    }
    const double r2 = sr * sr + si * si;
    worst = r2 > worst ? r2 : worst;
  }
  return std::sqrt(worst);
}

// The shortest member of family k under v_tol over [f_min, f_max], shorter than `shorter_than`
// (0: any), up to 3/f_min long. False when none.
bool shortest_of_family(int k, double f_min, double f_max, double zeta, double v_tol, double shorter_than,
                        InputShaper& out) {
  Family fam;
  fam.k = k;
  fam.f_min = f_min;
  fam.f_max = f_max;
  fam.zeta = zeta;
  fam.wc = kPi * (f_min + f_max);  // band centre, rad/s
  const double longest = shorter_than > 0.0 ? shorter_than : 3.0 / f_min;
  // A bracket [lo, hi]: margin(lo) > 0 (infeasible), margin(hi) ≤ 0.
  double lo = 0.0, hi = -1.0, m_lo = 1.0, m_hi = 0.0;
  for (int s = 1; s <= kScanSteps; ++s) {
    const double d = longest * s / kScanSteps;
    const double m = fam.best(d, s == 1 ? 0.0 : kFollow) - v_tol;  // continuation along the scan
    if (m <= 0.0) {
      hi = d;
      m_hi = m;
      break;
    }
    lo = d;
    m_lo = m;
  }
  if (hi < 0.0) return false;
  // Illinois: regula falsi that halves the weight of an end that stays.
  double best_a = fam.a, best_b = fam.b;
  int stuck = 0;
  for (int it = 0; it < kRootSteps && hi - lo > 1e-4 * hi; ++it) {
    double d = hi - m_hi * (hi - lo) / (m_hi - m_lo);
    if (!(d > lo && d < hi)) d = 0.5 * (lo + hi);
    const double m = fam.best(d, kNarrow) - v_tol;
    if (m <= 0.0) {
      hi = d;
      m_hi = m;
      best_a = fam.a;
      best_b = fam.b;
      if (stuck == -1) m_lo *= 0.5;
      stuck = -1;
    } else {
      lo = d;
      m_lo = m;
      if (stuck == 1) m_hi *= 0.5;
      stuck = 1;
    }
  }
  // The design grid is coarse: confirm on the dense grid, lengthening slightly if needed.
  fam.a = best_a;
  fam.b = best_b;
  for (int nudge = 0; nudge < 40; ++nudge) {
    const double d = hi * (1.0 + 0.0025 * nudge);
    if (nudge > 0) fam.best(d, kNarrow);
    InputShaper s;
    if (fam.build(d, s) && dense_worst(s, f_min, f_max, zeta) <= v_tol) {
      out = s;
      return true;
    }
  }
  return false;
}

// The best single-family shaper (4 and 3 impulses; 5 when neither fits). False when none.
bool single_band(double f_min, double f_max, double zeta, double v_tol, InputShaper& out, int& family) {
  bool found = false;
  static constexpr int kFamilies[3] = {4, 3, 5};  // the paper's 4-impulse family first: it prunes the rest
  for (int k : kFamilies) {
    if (k == 5 && found) break;
    InputShaper s;
    if (shortest_of_family(k, f_min, f_max, zeta, v_tol, found ? out.duration() : 0.0, s) &&
        (!found || s.duration() < out.duration())) {
      out = s;
      family = k;
      found = true;
    }
  }
  return found;
}

}  // namespace

Status band_shaper(double f_min, double f_max, double zeta, double v_tol, InputShaper& out, BandShaperReport* report) {
  if (!std::isfinite(f_min) || !std::isfinite(f_max) || !std::isfinite(zeta) || !std::isfinite(v_tol))
    return Status::kNotFinite;
  if (!(f_min > 0.0) || !(f_max >= f_min) || !(zeta >= 0.0 && zeta < 1.0) || !(v_tol > 0.0 && v_tol < 1.0))
    return Status::kInvalidArgument;
  InputShaper best;
  int family = 0, bands = 1;
  bool found = single_band(f_min, f_max, zeta, v_tol, best, family);
  // A band too wide for one family: sub-bands of equal frequency ratio, one shaper each, convolved.
  // On each sub-band its own shaper keeps the residual ≤ V_tol and every other one ≤ 1 (positive
  // impulses summing to 1), so the product stays ≤ V_tol over the whole band.
  for (int m = 2; m <= kMaxSubBands && !found; ++m) {
    const double ratio = std::pow(f_max / f_min, 1.0 / m);
    InputShaper total;
    bool ok = true;
    double lo = f_min;
    for (int k = 0; k < m && ok; ++k) {
      const double hi = k + 1 == m ? f_max : lo * ratio;
      InputShaper part;
      int fam = 0;
      ok = single_band(lo, hi, zeta, v_tol, part, fam);
      if (ok) ok = k == 0 ? (total = part, true) : convolve_shapers(InputShaper(total), part, total) == Status::kOk;
      lo = hi;
    }
    if (ok && dense_worst(total, f_min, f_max, zeta) <= v_tol) {
      best = total;
      family = 0;
      bands = m;
      found = true;
    }
  }
  if (!found) return Status::kNoConvergence;
  out = best;
  if (report) {
    report->max_residual = dense_worst(best, f_min, f_max, zeta);
    report->family_impulses = family;
    report->sub_bands = bands;
  }
  return Status::kOk;
}

}  // namespace cdpr
