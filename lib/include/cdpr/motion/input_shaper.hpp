// Input shapers as fixed-capacity impulse sequences S(t) = Σ A_i δ(t − t_i) (eq. 64).
// Single-mode designs (f, ζ): ZV, ZVD, ZVDD, MZV, EI, 2-hump EI, 3-hump EI, from their undamped
// impulse patterns at multiples of the damped half period, weighted by e^(−ζω t_i) for damping
// (which reproduces the classic damped ZV/ZVD forms exactly and keeps every zero of the pattern at
// the design frequency). Multi-mode: the paper's shaper of eq. (69-70), and the band shaper
// (cdpr/motion/band_shaper.hpp): the shortest positive shaper whose residual stays ≤ V_tol over a
// whole frequency band.
#pragma once

#include "cdpr/status.hpp"

namespace cdpr {

inline constexpr int kMaxImpulses = 32;

struct Impulse {
  double t = 0.0;  // s
  double a = 0.0;  // amplitude
};

struct InputShaper {
  int count = 0;
  Impulse impulses[kMaxImpulses];
  double duration() const { return count > 0 ? impulses[count - 1].t : 0.0; }  // ΔT = t_k
};

// Every shaper the library designs: the paper's multi-mode shaper (eq. 69-70), the band shaper,
// and the single-mode ones. The one list of kinds and their names, for every tool.
enum class ShaperKind { kMulti, kBand, kZv, kZvd, kZvdd, kMzv, kEi, kEi2, kEi3 };
inline constexpr ShaperKind kShaperKinds[] = {ShaperKind::kMulti, ShaperKind::kBand, ShaperKind::kZv,
                                              ShaperKind::kZvd,   ShaperKind::kZvdd, ShaperKind::kMzv,
                                              ShaperKind::kEi,    ShaperKind::kEi2,  ShaperKind::kEi3};

const char* shaper_kind_name(ShaperKind kind);  // "multi", "band", "zv", "zvd", ...
// The kind named `name` (as shaper_kind_name spells it); false when there is none.
bool parse_shaper_kind(const char* name, ShaperKind& kind);
bool is_single_mode(ShaperKind kind);  // zv … ei3

// A single-mode shaper for the frequency f (Hz) and damping ratio ζ ∈ [0, 1); v_tol (0 < V < 1) is
// the EI shapers' vibration level at f and unused by the others. kInvalidArgument for multi, band.
Status design_shaper(ShaperKind kind, double f_hz, double zeta, double v_tol, InputShaper& out);

// A shaper for the frequency band [f_min, f_max] of a move: multi (eq. 69-70), band (the shortest
// under v_tol), or a single-mode kind designed at the band's centre.
Status design_band_shaper(ShaperKind kind, double f_min, double f_max, double zeta, double v_tol, InputShaper& out);

// The paper's multi-mode zero-vibration shaper (eq. 69-70): zeros at f_min, (f_min + f_max)/2 and
// f_max, t1 = 0, ΣA = 1: Δt = 1/(f_min + f_max), a = 1/(4(1 − cos 2π f_min Δt)),
// A = [a, ½ − a, ½ − a, a] at 0, Δt, 2Δt, 3Δt.
Status multi_mode_shaper(double f_min, double f_max, InputShaper& out);

// The band shaper (the shortest positive shaper under v_tol over a band) is in
// cdpr/motion/band_shaper.hpp.

// S1 * S2: every pair of impulses, times added, amplitudes multiplied, equal times merged.
Status convolve_shapers(const InputShaper& a, const InputShaper& b, InputShaper& out);

// Residual vibration of a mode (f, ζ) after the shaped impulse, relative to the unshaped one
// (eq. 69, with damping: e^(−ζω t_k) |Σ A_i e^(ζω t_i) e^(i ω_d t_i)|).
double residual_vibration(const InputShaper& shaper, double f_hz, double zeta);

// ΣA = 1, times finite and strictly ascending from t_1 = 0, A > 0 unless allow_negative.
Status validate_shaper(const InputShaper& shaper, bool allow_negative = false);

}  // namespace cdpr
