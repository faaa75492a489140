// The trapezoidal motion law u(t) of eq. (62), from u(0) = 0 to u(T) = 1 with acceleration and
// deceleration phases of αT. The printed last branch needs +2t/T (not +t/T) for u(T) = 1 and
// continuity at (1 − α)T; that corrected form is implemented:
//   u = (t/T)² / (2α(1−α))                           t < αT
//   u = (2t/T − α) / (2(1−α))                        αT ≤ t ≤ (1−α)T
//   u = (−2α² + 2α − 1 + 2t/T − (t/T)²) / (2α(1−α))  t > (1−α)T
#pragma once

#include "cdpr/status.hpp"

namespace cdpr {

struct TrapezoidalLaw {
  double T = 1.0;      // s, total duration
  double alpha = 0.2;  // acceleration fraction, 0 < α ≤ 0.5
};

struct LawSample {
  double u = 0.0;    // position, 0..1
  double du = 0.0;   // 1/s
  double ddu = 0.0;  // 1/s²
};

// Refuses T ≤ 0, α outside (0, 0.5] and non-finite values.
Status make_trapezoid(double T, double alpha, TrapezoidalLaw& law);

// The shortest law that keeps every controlled coordinate k within |ζ̇_k| ≤ v_max[k] and
// |ζ̈_k| ≤ a_max[k] for the displacement Δ[k]: u̇ ≤ V = min v/|Δ| and ü ≤ A = min a/|Δ| give
// T = 1/V + V/A and αT = V/A (trapezoid) when V²/A < 1, else T = 2/√A, α = 1/2 (triangle).
// Coordinates with Δ = 0 do not constrain. Refuses non-positive limits or no displacement at all.
Status time_optimal_trapezoid(const double* displacement, const double* v_max, const double* a_max, int count,
                              TrapezoidalLaw& law);

// u, u̇, ü at time t (u = 0 before 0, 1 after T).
LawSample sample_law(const TrapezoidalLaw& law, double t);

// The law's acceleration magnitude, 1 / (α(1 − α)T²) (u-units per s²).
double law_acceleration(const TrapezoidalLaw& law);

// The law stopped at time t_stop: until then the law itself; from then on a deceleration at the law's
// own acceleration to rest, u̇(t_stop)/A later (at once the law itself when it is decelerating or done
// by then, since it stops as fast anyway). t_stop = +∞: the law.
LawSample sample_stopped_law(const TrapezoidalLaw& law, double t_stop, double t);

// ∫₀ᵗ u of the stopped law (u-units · s), in closed form: for the moving average
// of a jerk-limited law.
double integral_stopped_law(const TrapezoidalLaw& law, double t_stop, double t);

// The time the stopped law comes to rest (T without a stop).
double stopped_law_end(const TrapezoidalLaw& law, double t_stop);

// The times where the (stopped) law's acceleration jumps, ascending: 0, αT, (1 − α)T, T, or with a
// stop that acts the corners before t_stop, then t_stop and the time of rest. At most 5.
inline constexpr int kMaxLawCorners = 5;
int law_corners(const TrapezoidalLaw& law, double t_stop, double* corners);

}  // namespace cdpr
