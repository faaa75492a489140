#include "cdpr/motion/input_shaper.hpp"

#include <cmath>

#include "cdpr/capacity.hpp"

namespace cdpr {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

bool valid_mode(double f_hz, double zeta) {
  return std::isfinite(f_hz) && std::isfinite(zeta) && f_hz > 0.0 && zeta >= 0.0 && zeta < 1.0;
}

// An undamped pattern a_i at phases (in half damped periods) h_i, weighted for damping.
Status from_pattern(const double* a, const double* half_periods, int count, double f_hz, double zeta,
                    InputShaper& out) {
  const double w = kTwoPi * f_hz;
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  InputShaper s;
  s.count = count;
  double sum = 0.0;
  for (int i = 0; i < count; ++i) {
    s.impulses[i].t = half_periods[i] * kPi / wd;
    s.impulses[i].a = a[i] * std::exp(-zeta * w * s.impulses[i].t);
    sum += s.impulses[i].a;
  }
  for (int i = 0; i < count; ++i) s.impulses[i].a /= sum;
  const Status st = validate_shaper(s);
  if (st == Status::kOk) out = s;
  return st;
}

}  // namespace

const char* shaper_kind_name(ShaperKind kind) {
  switch (kind) {
    case ShaperKind::kMulti: return "multi";
    case ShaperKind::kBand: return "band";
    case ShaperKind::kZv: return "zv";
    case ShaperKind::kZvd: return "zvd";
    case ShaperKind::kZvdd: return "zvdd";
    case ShaperKind::kMzv: return "mzv";
    case ShaperKind::kEi: return "ei";
    case ShaperKind::kEi2: return "ei2";
    case ShaperKind::kEi3: return "ei3";
  }
  return "?";
}

bool parse_shaper_kind(const char* name, ShaperKind& kind) {
  for (ShaperKind k : kShaperKinds) {
    const char* a = shaper_kind_name(k);
    const char* b = name;
    while (*a && *a == *b) ++a, ++b;
    if (*a == 0 && *b == 0) {
      kind = k;
      return true;
    }
  }
  return false;
}

bool is_single_mode(ShaperKind kind) { return kind != ShaperKind::kMulti && kind != ShaperKind::kBand; }

Status design_band_shaper(ShaperKind kind, double f_min, double f_max, double zeta, double v_tol, InputShaper& out) {
  switch (kind) {
    case ShaperKind::kMulti: return multi_mode_shaper(f_min, f_max, out);
    case ShaperKind::kBand: return band_shaper(f_min, f_max, zeta, v_tol, out);
    default: return design_shaper(kind, 0.5 * (f_min + f_max), zeta, v_tol, out);
  }
}

Status design_shaper(ShaperKind type, double f_hz, double zeta, double v_tol, InputShaper& out) {
  if (!is_single_mode(type)) return Status::kInvalidArgument;
  if (!valid_mode(f_hz, zeta)) return std::isfinite(f_hz) && std::isfinite(zeta) ? Status::kInvalidArgument
                                                                                 : Status::kNotFinite;
  const bool ei = type == ShaperKind::kEi || type == ShaperKind::kEi2 || type == ShaperKind::kEi3;
  if (ei && !(v_tol > 0.0 && v_tol < 1.0)) return std::isfinite(v_tol) ? Status::kInvalidArgument : Status::kNotFinite;
  const double V = v_tol;
  switch (type) {
    case ShaperKind::kZv: {
      const double a[2] = {1, 1}, h[2] = {0, 1};
      return from_pattern(a, h, 2, f_hz, zeta, out);
    }
    case ShaperKind::kZvd: {
      const double a[3] = {1, 2, 1}, h[3] = {0, 1, 2};
      return from_pattern(a, h, 3, f_hz, zeta, out);
    }
    case ShaperKind::kZvdd: {
      const double a[4] = {1, 3, 3, 1}, h[4] = {0, 1, 2, 3};
      return from_pattern(a, h, 4, f_hz, zeta, out);
    }
    case ShaperKind::kMzv: {
      // Three impulses 3/8 of a period apart (ω Δt = 3π/4): A2 = √2 A1 cancels the mode.
      const double a[3] = {1, std::sqrt(2.0), 1}, h[3] = {0, 0.75, 1.5};
      return from_pattern(a, h, 3, f_hz, zeta, out);
    }
    case ShaperKind::kEi: {
      const double a[3] = {(1 + V) / 4, (1 - V) / 2, (1 + V) / 4}, h[3] = {0, 1, 2};
      return from_pattern(a, h, 3, f_hz, zeta, out);
    }
    case ShaperKind::kEi2: {
      const double X = std::cbrt(V * V * (std::sqrt(1 - V * V) + 1));
      const double a1 = (3 * X * X + 2 * X + 3 * V * V) / (16 * X);
      const double a[4] = {a1, 0.5 - a1, 0.5 - a1, a1}, h[4] = {0, 1, 2, 3};
      return from_pattern(a, h, 4, f_hz, zeta, out);
    }
    case ShaperKind::kEi3: {
      const double a1 = (1 + 3 * V + 2 * std::sqrt(2 * V * (V + 1))) / 16;
      const double a2 = (1 - V) / 4;
      const double a[5] = {a1, a2, 1 - 2 * (a1 + a2), a2, a1}, h[5] = {0, 1, 2, 3, 4};
      return from_pattern(a, h, 5, f_hz, zeta, out);
    }
    case ShaperKind::kMulti:
    case ShaperKind::kBand:
      break;
  }
  return Status::kInvalidArgument;
}

Status multi_mode_shaper(double f_min, double f_max, InputShaper& out) {
  if (!std::isfinite(f_min) || !std::isfinite(f_max)) return Status::kNotFinite;
  if (!(f_min > 0.0) || !(f_max > f_min)) return Status::kInvalidArgument;
  const double dt = 1.0 / (f_min + f_max);
  const double a = 1.0 / (4.0 * (1.0 - std::cos(kTwoPi * f_min * dt)));
  InputShaper s;
  s.count = 4;
  const double amp[4] = {a, 0.5 - a, 0.5 - a, a};
  for (int i = 0; i < 4; ++i) s.impulses[i] = Impulse{i * dt, amp[i]};
  const Status st = validate_shaper(s);  // refuses f_max > 5 f_min, where ½ − a < 0
  if (st == Status::kOk) out = s;
  return st;
}

Status convolve_shapers(const InputShaper& a, const InputShaper& b, InputShaper& out) {
  if (a.count < 1 || b.count < 1) return Status::kInvalidArgument;
  InputShaper s;
  for (int i = 0; i < a.count; ++i) {
    for (int j = 0; j < b.count; ++j) {
      const Impulse p{a.impulses[i].t + b.impulses[j].t, a.impulses[i].a * b.impulses[j].a};
      // Insert sorted, merging equal times.
      int k = 0;
      while (k < s.count && s.impulses[k].t < p.t - 1e-12) ++k;
      if (k < s.count && std::fabs(s.impulses[k].t - p.t) <= 1e-12) {
        s.impulses[k].a += p.a;
        continue;
      }
      if (s.count == kMaxImpulses) return Status::kInvalidArgument;  // over capacity
      for (int m = s.count; m > k; --m) s.impulses[m] = s.impulses[m - 1];
      s.impulses[k] = p;
      ++s.count;
    }
  }
  out = s;
  return Status::kOk;
}

double residual_vibration(const InputShaper& shaper, double f_hz, double zeta) {
  const double w = kTwoPi * f_hz, wd = w * std::sqrt(1.0 - zeta * zeta);
  const double tk = shaper.duration();
  double re = 0.0, im = 0.0;
  for (int i = 0; i < shaper.count; ++i) {
    const double t = shaper.impulses[i].t;
    const double g = shaper.impulses[i].a * std::exp(-zeta * w * (tk - t));
    re += g * std::cos(wd * t);
    im += g * std::sin(wd * t);
  }
  return std::sqrt(re * re + im * im);
}

Status validate_shaper(const InputShaper& s, bool allow_negative) {
  if (s.count < 1 || s.count > kMaxImpulses) return Status::kInvalidArgument;
  double sum = 0.0;
  for (int i = 0; i < s.count; ++i) {
    const Impulse& p = s.impulses[i];
    if (!std::isfinite(p.t) || !std::isfinite(p.a)) return Status::kNotFinite;
    if (i == 0 && p.t != 0.0) return Status::kInvalidArgument;
    if (i > 0 && !(p.t > s.impulses[i - 1].t)) return Status::kInvalidArgument;
    if (!allow_negative && !(p.a > 0.0)) return Status::kInvalidArgument;
    sum += p.a;
  }
  if (std::fabs(sum - 1.0) > 1e-9) return Status::kInvalidArgument;
  return Status::kOk;
}

// ---- band shaper -------------------------------------------------------------------------------
namespace {

constexpr int kGrid = 16;         // design grid over the band (the dense check guards it)
constexpr int kCheckGrid = 256;   // verification grid
constexpr int kScanSteps = 32;    // duration scan
constexpr int kBisections = 18;
constexpr int kAmplitudeScan = 8;
constexpr int kGoldenSteps = 16;

// Precomputed phasors of one spacing Δ: residual_j = |Σ_i A_i p[j][i]|.
struct Phasors {
  int impulses = 0;
  double re[kGrid][5];
  double im[kGrid][5];
};

void phasors(double f_min, double f_max, double zeta, double spacing, int k, Phasors& p) {
  p.impulses = k;
  for (int j = 0; j < kGrid; ++j) {
    const double f = f_min + (f_max - f_min) * j / (kGrid - 1);
    const double w = kTwoPi * f, wd = w * std::sqrt(1.0 - zeta * zeta);
    // Powers of one phasor and one decay per frequency instead of k of each.
    const double step_re = std::cos(wd * spacing), step_im = std::sin(wd * spacing);
    const double decay = std::exp(-zeta * w * spacing);
    double g = 1.0;  // e^(−ζω(k−1−i)Δ), built from the last impulse backwards
    double gains[5];
    for (int i = k - 1; i >= 0; --i) {
      gains[i] = g;
      g *= decay;
    }
    double re = 1.0, im = 0.0;  // e^(i ω_d i Δ)
    for (int i = 0; i < k; ++i) {
      p.re[j][i] = gains[i] * re;
      p.im[j][i] = gains[i] * im;
      const double next_re = re * step_re - im * step_im;
      im = re * step_im + im * step_re;
      re = next_re;
    }
  }
}

// Symmetric amplitudes of the family (k = 3: [a, 1−2a, a]; 4: [a, ½−a, ½−a, a];
// 5: [a, b, 1−2a−2b, b, a]) weighted by e^(−ζ ω_c t_i) and normalised.
int family_amplitudes(int k, double a, double b, double zeta, double wc, double spacing, double* A) {
  if (k == 3) { A[0] = a; A[1] = 1 - 2 * a; A[2] = a; }
  if (k == 4) { A[0] = a; A[1] = 0.5 - a; A[2] = 0.5 - a; A[3] = a; }
  if (k == 5) { A[0] = a; A[1] = b; A[2] = 1 - 2 * a - 2 * b; A[3] = b; A[4] = a; }
  double sum = 0.0;
  for (int i = 0; i < k; ++i) {
    if (!(A[i] > 0.0)) return 0;
    A[i] *= std::exp(-zeta * wc * i * spacing);
    sum += A[i];
  }
  for (int i = 0; i < k; ++i) A[i] /= sum;
  return k;
}

double worst_on_grid(const Phasors& p, const double* A) {
  double worst = 0.0;
  for (int j = 0; j < kGrid; ++j) {
    double re = 0.0, im = 0.0;
    for (int i = 0; i < p.impulses; ++i) {
      re += A[i] * p.re[j][i];
      im += A[i] * p.im[j][i];
    }
    worst = std::fmax(worst, re * re + im * im);
  }
  return std::sqrt(worst);
}

// Best worst-case residual over the family's amplitude parameter(s) at one spacing.
double best_amplitudes(const Phasors& p, double zeta, double wc, double spacing, double& a_best, double& b_best) {
  const int k = p.impulses;
  double A[5];
  auto cost = [&](double a, double b) {
    return family_amplitudes(k, a, b, zeta, wc, spacing, A) ? worst_on_grid(p, A) : 1e9;
  };
  const double a_hi = k == 3 ? 0.5 : (k == 4 ? 0.5 : 0.5);
  double best = 1e9;
  a_best = 0.25;
  b_best = 0.25;
  // Coarse scan, then golden-section refinement on a (and b for five impulses, one sweep each).
  for (int s = 1; s < kAmplitudeScan; ++s) {
    const double a = a_hi * s / kAmplitudeScan;
    if (k == 5) {
      for (int r = 1; r < kAmplitudeScan; ++r) {
        const double b = 0.5 * r / kAmplitudeScan;
        const double c = cost(a, b);
        if (c < best) { best = c; a_best = a; b_best = b; }
      }
    } else {
      const double c = cost(a, 0.0);
      if (c < best) { best = c; a_best = a; }
    }
  }
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int sweep = 0; sweep < (k == 5 ? 2 : 1); ++sweep) {
    for (int which = 0; which < (k == 5 ? 2 : 1); ++which) {
      double lo = (which == 0 ? a_best : b_best) - 0.5 / kAmplitudeScan;
      double hi = (which == 0 ? a_best : b_best) + 0.5 / kAmplitudeScan;
      for (int it = 0; it < kGoldenSteps; ++it) {
        const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
        const double c1 = which == 0 ? cost(x1, b_best) : cost(a_best, x1);
        const double c2 = which == 0 ? cost(x2, b_best) : cost(a_best, x2);
        if (c1 < c2) hi = x2; else lo = x1;
      }
      const double x = 0.5 * (lo + hi);
      const double c = which == 0 ? cost(x, b_best) : cost(a_best, x);
      if (c < best) {
        best = c;
        if (which == 0) a_best = x; else b_best = x;
      }
    }
  }
  return best;
}

// Worst residual of a uniformly spaced shaper on the dense grid (phasor powers, one sincos and one
// exp per frequency).
double dense_worst(const InputShaper& s, double f_min, double f_max, double zeta) {
  const int k = s.count;
  const double spacing = k > 1 ? s.impulses[1].t : 0.0;
  double worst = 0.0;
  for (int j = 0; j < kCheckGrid; ++j) {
    const double f = f_min + (f_max - f_min) * j / (kCheckGrid - 1);
    const double w = kTwoPi * f, wd = w * std::sqrt(1.0 - zeta * zeta);
    const double step_re = std::cos(wd * spacing), step_im = std::sin(wd * spacing);
    const double growth = std::exp(zeta * w * spacing);
    double re = 0.0, im = 0.0, pr = 1.0, pi = 0.0, g = 1.0;
    for (int i = 0; i < k; ++i) {
      re += s.impulses[i].a * g * pr;
      im += s.impulses[i].a * g * pi;
      const double next = pr * step_re - pi * step_im;
      pi = pr * step_im + pi * step_re;
      pr = next;
      g *= growth;
    }
    const double scale = std::exp(-zeta * w * spacing * (k - 1));
    worst = std::fmax(worst, scale * std::sqrt(re * re + im * im));
  }
  return worst;
}

bool build(int k, double spacing, double a, double b, double zeta, double wc, InputShaper& s) {
  double A[5];
  if (!family_amplitudes(k, a, b, zeta, wc, spacing, A)) return false;
  s.count = k;
  for (int i = 0; i < k; ++i) s.impulses[i] = Impulse{i * spacing, A[i]};
  return true;
}

}  // namespace

Status band_shaper(double f_min, double f_max, double zeta, double v_tol, InputShaper& out, BandShaperReport* report) {
  if (!std::isfinite(f_min) || !std::isfinite(f_max) || !std::isfinite(zeta) || !std::isfinite(v_tol))
    return Status::kNotFinite;
  if (!(f_min > 0.0) || !(f_max >= f_min) || !(zeta >= 0.0 && zeta < 1.0) || !(v_tol > 0.0 && v_tol < 1.0))
    return Status::kInvalidArgument;
  const double wc = kPi * (f_min + f_max);  // band centre, rad/s
  const double longest = 3.0 / f_min;
  bool found = false;
  InputShaper best;
  int best_family = 0;
  // The 3- and 4-impulse families first; the 5-impulse family (two parameters, ten times the cost)
  // only when neither meets the tolerance.
  static constexpr int kFamilies[3] = {4, 3, 5};  // the paper's 4-impulse family first: it prunes the rest
  for (int family = 0; family < 3; ++family) {
    const int k = kFamilies[family];
    if (k == 5 && found) break;
    Phasors p;
    double a = 0, b = 0;
    auto feasible = [&](double duration) {
      const double spacing = duration / (k - 1);
      phasors(f_min, f_max, zeta, spacing, k, p);
      return best_amplitudes(p, zeta, wc, spacing, a, b) <= v_tol;
    };
    double lo = 0.0, hi = -1.0;
    for (int s = 1; s <= kScanSteps; ++s) {
      const double d = longest * s / kScanSteps;
      if (found && d >= best.duration()) break;  // cannot beat the best family so far
      if (feasible(d)) { hi = d; break; }
      lo = d;
    }
    if (hi < 0.0) continue;
    for (int it = 0; it < kBisections; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (feasible(mid)) hi = mid; else lo = mid;
    }
    // The design grid is coarse: confirm on a dense grid, lengthening slightly if needed.
    InputShaper s;
    bool ok = false;
    for (int nudge = 0; nudge < 40 && !ok; ++nudge) {
      const double d = hi * (1.0 + 0.0025 * nudge);
      feasible(d);
      ok = build(k, d / (k - 1), a, b, zeta, wc, s) && validate_shaper(s) == Status::kOk &&
           dense_worst(s, f_min, f_max, zeta) <= v_tol;
    }
    if (ok && (!found || s.duration() < best.duration())) {
      best = s;
      best_family = k;
      found = true;
    }
  }
  if (!found) return Status::kNoConvergence;
  out = best;
  if (report) {
    report->max_residual = dense_worst(best, f_min, f_max, zeta);
    report->family_impulses = best_family;
  }
  return Status::kOk;
}

}  // namespace cdpr
