// The band shaper: the shortest positive input shaper whose residual vibration (eq. 69, with
// damping) stays ≤ V_tol at every frequency of a band [f_min, f_max].
//
// Method (lib/src/motion/band_shaper.cpp): for a fixed duration T, the least worst-case residual
// over positive impulses in [0, T] summing to 1 is the value of a zero-sum game between impulse
// times t (the shaper) and cuts (f, θ) (the residual's projection Re(e^{−iθ} V(f)) ≤ r, whose
// envelope over θ is |V(f)|). It is solved in continuous time and frequency by a double oracle
// (row and column generation): a small fixed-capacity LP (dense simplex tableau, bounded pivots,
// its solution cleaned by one refinement step against the basis) over the times and cuts found so
// far, then each side's best reply
// on a fine scan refined by Newton steps (the worst frequency of the shaper, the best time against
// the cut mixture). The shaper's worst residual is an upper bound on the game value, the cut
// mixture's best time a lower bound: a duration is decided feasible (upper ≤ V_tol) or infeasible
// (lower > V_tol, a certificate that no positive shaper that short exists), and the shortest
// duration is bracketed, from a fitted first guess, by regula falsi on those decisions. Why not an
// LP over a fixed time grid:
// its size grows with the band (hundreds of columns, as the GLPK check in the tests uses), while
// the optimum needs only a dozen impulses; generating them keeps the LP small (≤ kMaxCuts rows)
// and the times exact, not rounded to a grid.
#pragma once

#include "cdpr/motion/input_shaper.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

struct BandShaperReport {
  double max_residual = 0.0;  // over a dense grid of the band (≤ V_tol)
  double lower_bound = 0.0;   // s: no positive shaper shorter than this meets V_tol (dual certificate)
  int durations = 0;          // durations T evaluated
  int iterations = 0;         // oracle rounds over all durations
};

// The shortest positive shaper (impulses ≤ kMaxImpulses, t_1 = 0, ΣA = 1, A > 0) whose residual
// vibration with damping ζ stays ≤ v_tol on [f_min, f_max]. Heap-free and bounded; kNoConvergence
// when no duration up to 12 / f_min is decided feasible within the bounds, kInvalidArgument for a
// band, damping or tolerance outside f_min > 0, f_max ≥ f_min, 0 ≤ ζ < 1, 0 < v_tol < 1.
Status band_shaper(double f_min, double f_max, double zeta, double v_tol, InputShaper& out,
                   BandShaperReport* report = nullptr);

}  // namespace cdpr
