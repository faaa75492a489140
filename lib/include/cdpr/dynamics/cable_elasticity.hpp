// The cables' axial dynamics, for a tension prediction that a move's acceptance can rest on. The
// paper's model has rigid cables; real ones stretch, and every step in a cable's acceleration (the
// corners of a trapezoid) rings them at their axial frequencies, which the rigid tensions cannot show.
//
// Each cable is a spring-damper as the host plant models it: stiffness k_i = EA/l0_i (l0: the length
// the winch has paid out) and damping c_i = 2ζ_c√(k_i m) on the rate of stretch. Linearised about the
// rigid motion (the internal dynamics, whose tensions τ_r carry the platform along it), the platform's
// departure from the rigid pose, seen as cable lengths z = δl, obeys
//   z̈ + A C ż + A K z = A (τ_r + K w + C ẇ),   A = Ξ M⁻¹ Ξᵀ (the inverse mass the cables see),
// where w = l0 − L is how the drives' lengths depart from the generator's smooth lengths L: CiA 402
// drives in cyclic synchronous position interpolate their targets linearly over each period, and the
// targets are whole encoder counts (both matter for stiff cables: a count of the prototype's winch is
// 31 µm, 200 N on a steel-like cable). The tension is τ = K (z − w) + C (ż − ẇ); at rest it is τ_r, and for
// EA → ∞ it tends to τ_r at every instant: the rigid prediction is the limit.
// In y = K^{1/2} z the system is ÿ + D ẏ + B y = B r, r = K^{-1/2} (τ_r + C ẇ) + K^{1/2} w, with
// B = K^{1/2} A K^{1/2} symmetric positive definite: its eigenvectors are the axial modes, ω_j² its
// eigenvalues (about 9-50 Hz for the prototype at EA = 1e5 N). Each control period the modes are taken
// at the period's end (the last period's carried there by Jacobi rotations, to rounding; from scratch
// when two frequencies come close) and each modal oscillator is advanced exactly (closed form, stable at any ω h)
// under the forcing over the period (linear in τ_r, quadratic in w); the damping is taken modal
// (ζ_j from the diagonal of the projected damping: ζ_c for one cable and a point mass). Not modelled:
// a lag of the drives' position loops, and the elastic sag of the free motions (second order).
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

// The cables' elasticity as the planner assumes it (the robot file's `sim` section, as the plant).
struct CableElasticity {
  double ea = 0.0;        // N, E·A of every cable; 0: rigid cables (the paper's model, no filter)
  double damping = 0.05;  // damping ratio ζ_c of one cable's axial mode with the platform's mass
  // How the drives move the cables: CiA 402 CSP, linear between whole-count targets (true), or along
  // the generator's smooth lengths exactly (false: w = 0; the limit EA → ∞ is then the rigid model).
  bool csp_drives = true;
  // N: how far below its prediction the plant's minimum tension has been found (tests/integration/
  // elastic_tension_test.cpp: Section VI across EA 1e5-1e7 N, within 2.5 N). A plan is accepted only
  // when its predicted minimum clears the requested minimum by this much, so that an accepted move
  // stays above the requested minimum in the plant.
  double margin = 2.5;
  bool rigid() const { return !(ea > 0.0); }
};

// kInvalidArgument for a negative or non-finite EA or margin, or a damping ratio outside [0, 1).
Status validate_elasticity(const CableElasticity& e);

// The axial modes at one pose: ω_j (rad/s, ascending) of B for unstretched lengths l0.
struct AxialModes {
  int n = 0;
  double omega[kMaxCables] = {};
  double zeta[kMaxCables] = {};
};
Status axial_modes(const Robot& robot, const CableElasticity& e, const Mat3<double>& R, const MatN6<double>& Xi,
                   const VecN<double>& l0, AxialModes& out);

// One sample of the stream the filter follows: at the end of a control period.
struct ElasticSample {
  Mat3<double> R;          // platform rotation at the sample
  MatN6<double> Xi;        // Ξ there (eq. 5-6)
  VecN<double> tensions;   // τ_r: the rigid tensions (internal dynamics)
  VecN<double> lengths;    // L: the generator's lengths
  VecN<double> rates;      // L̇
  VecN<double> commanded;  // l0 at the sample: L as the drives get it (whole counts; L without CSP)
};

class ElasticTensionFilter {
 public:
  // At rest in equilibrium at `first` (the platform hangs on τ_r). kInvalidArgument for bad settings
  // or a rigid EA (nothing to filter).
  Status reset(const Robot& robot, const CableElasticity& e, const ElasticSample& first);
  // Advances one period h to `next`; `tensions` receives the elastic tensions there (may go
  // negative: a slack cable, where the linear model stops being the plant's).
  Status process(double h, const ElasticSample& next, VecN<double>& tensions);
  const AxialModes& modes() const { return modes_; }  // at the last sample

 private:
  const Robot* robot_ = nullptr;
  CableElasticity e_;
  // What the next period needs of the last sample (its forcing's start; not the pose).
  struct Start {
    VecN<double> tensions, lengths, rates, commanded;
    static Start of(const ElasticSample& s) { return Start{s.tensions, s.lengths, s.rates, s.commanded}; }
  };
  Start prev_;
  VecN<double> z_, z_dot_;  // m, m/s: the departure from the rigid motion, as cable lengths
  AxialModes modes_;
  MatNN<double> modes_v_;  // the modes at the last sample (eigenvectors of B, columns): the next one's start
  // Each mode's cos, sin (ω_d h) and exp(−ζ ω h) over the last period, carried to the next by the
  // angle-addition formulas while the modes are tracked (libm's sincos and exp were a quarter of the
  // filter's time; the modes change by about 4e-4 rad per period on Section VI's move).
  struct Carry {
    double angle[kMaxCables] = {}, cs[kMaxCables] = {}, sn[kMaxCables] = {};
    double rate[kMaxCables] = {}, decay[kMaxCables] = {};  // ζ ω h and exp(−ζ ω h)
    int periods = -1;                                      // since libm's values (−1: none to carry)
  };
  Carry carry_;
};

}  // namespace cdpr
