#include "cdpr/motion/input_shaper.hpp"

#include "cdpr/name_lookup.hpp"

#include <cmath>

#include "cdpr/capacity.hpp"
#include "cdpr/motion/band_shaper.hpp"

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
    case ShaperKind::kMulti:
      return "multi";
    case ShaperKind::kBand:
      return "band";
    case ShaperKind::kZv:
      return "zv";
    case ShaperKind::kZvd:
      return "zvd";
    case ShaperKind::kZvdd:
      return "zvdd";
    case ShaperKind::kMzv:
      return "mzv";
    case ShaperKind::kEi:
      return "ei";
    case ShaperKind::kEi2:
      return "ei2";
    case ShaperKind::kEi3:
      return "ei3";
  }
  return "?";
}

bool parse_shaper_kind(const char* name, ShaperKind& kind) {
  return find_by_name(name, kShaperKinds, shaper_kind_name, kind);
}

bool is_single_mode(ShaperKind kind) {
  return kind != ShaperKind::kMulti && kind != ShaperKind::kBand;
}

Status design_band_shaper(ShaperKind kind, double f_min, double f_max, double zeta, double v_tol, InputShaper& out) {
  switch (kind) {
    case ShaperKind::kMulti:
      return multi_mode_shaper(f_min, f_max, out);
    case ShaperKind::kBand:
      return band_shaper(f_min, f_max, zeta, v_tol, out);
    default:
      return design_shaper(kind, 0.5 * (f_min + f_max), zeta, v_tol, out);
  }
}

Status design_shaper(ShaperKind type, double f_hz, double zeta, double v_tol, InputShaper& out) {
  if (!is_single_mode(type)) return Status::kInvalidArgument;
  if (!valid_mode(f_hz, zeta))
    return std::isfinite(f_hz) && std::isfinite(zeta) ? Status::kInvalidArgument : Status::kNotFinite;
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

}  // namespace cdpr
