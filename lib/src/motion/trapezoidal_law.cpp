#include "cdpr/motion/trapezoidal_law.hpp"

#include <cmath>

namespace cdpr {

Status make_trapezoid(double T, double alpha, TrapezoidalLaw& law) {
  if (!std::isfinite(T) || !std::isfinite(alpha)) return Status::kNotFinite;
  if (!(T > 0.0) || !(alpha > 0.0) || alpha > 0.5) return Status::kInvalidArgument;
  law.T = T;
  law.alpha = alpha;
  return Status::kOk;
}

Status time_optimal_trapezoid(const double* displacement, const double* v_max, const double* a_max, int count,
                              TrapezoidalLaw& law) {
  double V = 0.0, A = 0.0;
  bool moving = false;
  for (int k = 0; k < count; ++k) {
    if (!std::isfinite(displacement[k]) || !std::isfinite(v_max[k]) || !std::isfinite(a_max[k]))
      return Status::kNotFinite;
    if (!(v_max[k] > 0.0) || !(a_max[k] > 0.0)) return Status::kInvalidArgument;
    const double d = std::fabs(displacement[k]);
    if (d == 0.0) continue;
    const double vk = v_max[k] / d, ak = a_max[k] / d;
    V = moving ? std::fmin(V, vk) : vk;
    A = moving ? std::fmin(A, ak) : ak;
    moving = true;
  }
  if (!moving) return Status::kInvalidArgument;
  if (V * V / A < 1.0) return make_trapezoid(1.0 / V + V / A, (V / A) / (1.0 / V + V / A), law);
  return make_trapezoid(2.0 / std::sqrt(A), 0.5, law);
}

LawSample sample_law(const TrapezoidalLaw& law, double t) {
  LawSample s;
  const double T = law.T, a = law.alpha;
  if (t <= 0.0) return s;
  if (t >= T) {
    s.u = 1.0;
    return s;
  }
  const double tau = t / T, k = 2.0 * a * (1.0 - a);
  if (tau < a) {
    s.u = tau * tau / k;
    s.du = 2.0 * tau / (k * T);
    s.ddu = 2.0 / (k * T * T);
  } else if (tau <= 1.0 - a) {
    s.u = (2.0 * tau - a) / (2.0 * (1.0 - a));
    s.du = 1.0 / ((1.0 - a) * T);
  } else {
    s.u = (-2.0 * a * a + 2.0 * a - 1.0 + 2.0 * tau - tau * tau) / k;
    s.du = (2.0 - 2.0 * tau) / (k * T);
    s.ddu = -2.0 / (k * T * T);
  }
  return s;
}

double law_acceleration(const TrapezoidalLaw& law) {
  return 1.0 / (law.alpha * (1.0 - law.alpha) * law.T * law.T);
}

namespace {
// Whether a stop at t_stop changes the law: only before its deceleration begins.
bool stop_acts(const TrapezoidalLaw& law, double t_stop) {
  return t_stop < (1.0 - law.alpha) * law.T;
}
}  // namespace

LawSample sample_stopped_law(const TrapezoidalLaw& law, double t_stop, double t) {
  if (t <= t_stop || !stop_acts(law, t_stop)) return sample_law(law, t);
  const LawSample at_stop = sample_law(law, t_stop);
  const double A = law_acceleration(law);
  const double rest = at_stop.du / A;  // time to rest
  const double dt = t - t_stop < rest ? t - t_stop : rest;
  LawSample s;
  s.u = at_stop.u + at_stop.du * dt - 0.5 * A * dt * dt;
  s.du = at_stop.du - A * dt;
  s.ddu = t - t_stop < rest ? -A : 0.0;
  return s;
}

namespace {
// ∫₀ᵗ u of the law itself, in closed form per branch (τ = t/T, k = 2α(1−α)):
//   τ < α: T τ³/(3k);  α ≤ τ ≤ 1−α: P(αT) + T (τ² − ατ)/(2(1−α));
//   τ > 1−α: P((1−α)T) + T [(−2α² + 2α − 1) σ + σ² − σ³/3]/k from σ = 1−α to τ;  t > T: P(T) + (t − T).
double integral_law(const TrapezoidalLaw& law, double t) {
  if (!(t > 0.0)) return 0.0;
  const double T = law.T, a = law.alpha, k = 2.0 * a * (1.0 - a);
  const auto first = [&](double tau) { return T * tau * tau * tau / (3.0 * k); };
  const auto middle = [&](double tau) { return first(a) + T * (tau * tau - a * tau) / (2.0 * (1.0 - a)); };
  const auto last = [&](double tau) {
    const auto F = [&](double x) { return (-2.0 * a * a + 2.0 * a - 1.0) * x + x * x - x * x * x / 3.0; };
    return middle(1.0 - a) + T * (F(tau) - F(1.0 - a)) / k;
  };
  const double tau = t / T;
  if (tau < a) return first(tau);
  if (tau <= 1.0 - a) return middle(tau);
  if (tau < 1.0) return last(tau);
  return last(1.0) + (t - T);
}
}  // namespace

double integral_stopped_law(const TrapezoidalLaw& law, double t_stop, double t) {
  if (t <= t_stop || !stop_acts(law, t_stop)) return integral_law(law, t);
  // After the stop: from u(t_stop), u̇(t_stop) at −A to rest, then at rest.
  const double t0 = t_stop > 0.0 ? t_stop : 0.0;
  const LawSample at = sample_law(law, t0);
  const double A = law_acceleration(law), rest = at.du / A;
  const double d = t - t0 < rest ? t - t0 : rest;
  const double moving = at.u * d + 0.5 * at.du * d * d - A * d * d * d / 6.0;
  const double u_end = at.u + at.du * d - 0.5 * A * d * d;
  return integral_law(law, t0) + moving + u_end * (t - t0 - d);
}

double stopped_law_end(const TrapezoidalLaw& law, double t_stop) {
  if (!stop_acts(law, t_stop)) return law.T;
  const double t0 = t_stop > 0.0 ? t_stop : 0.0;
  return t0 + sample_law(law, t0).du / law_acceleration(law);
}

int law_corners(const TrapezoidalLaw& law, double t_stop, double* corners) {
  const double plain[4] = {0.0, law.alpha * law.T, (1.0 - law.alpha) * law.T, law.T};
  int count = 0;
  const bool stops = stop_acts(law, t_stop);
  for (double c : plain)
    if (!stops || c < t_stop) corners[count++] = c;
  if (stops) {
    if (t_stop > 0.0) corners[count++] = t_stop;
    corners[count++] = stopped_law_end(law, t_stop);
  }
  return count;
}

}  // namespace cdpr
