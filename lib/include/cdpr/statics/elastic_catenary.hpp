// The elastic catenary of one cable (Irvine, "Cable Structures", 1981, eq. 2.23-2.24): a cable of
// unstretched length L, weight w per unstretched metre and axial stiffness EA hanging between the
// attachment A (s = 0) and the pulley's exit point B (s = L), s the unstretched arc length.
// The tension's horizontal component H is constant, its vertical one V(s) = V_A + w s, T = √(H² + V²):
//   x = H L/EA + ∫₀ᴸ H/T ds = H L/EA + (H/w)[asinh(V_B/H) − asinh(V_A/H)]
//   z = (V_A L + w L²/2)/EA + ∫₀ᴸ V/T ds = (V_A L + w L²/2)/EA + (√(H² + V_B²) − √(H² + V_A²))/w
// with V_B = V_A + w L, x the horizontal and z the vertical distance from A to B (up: against gravity).
// Both integrals are written as divided differences (L·R, L(V_A + V_B)/(T_A + T_B)), which stay exact
// as w → 0: the same equations then give the straight elastic cable, and no 1/w appears anywhere.
// Given A, B, L, w and EA, a bounded 2-D Newton finds (H, V_A); the forces on the platform and on the
// pulley, the tensions at both ends and at the lowest point, and the derivatives follow.
#pragma once

#include <cmath>

#include "cdpr/capacity.hpp"
#include "cdpr/solver/bounded_newton.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

template <class S>
struct CatenaryInput {
  Vec3<S> start;  // B, the pulley's exit point (world)
  Vec3<S> end;    // A, the attachment point (world)
  Vec3<S> up;     // unit vector against gravity
  S length;       // L, the unstretched free length from B to A (m)
  S weight;       // w = μ |g|, N per unstretched metre (≥ 0; 0: the straight elastic cable)
  S ea;           // EA (N); 0: inextensible
};

template <class S>
struct CatenarySolution {
  S horizontal = S(0);      // H (N), the horizontal component of the tension, constant along the span
  S vertical_end = S(0);    // V_A (N): the tension's vertical component at A, positive when the cable rises from A
  S vertical_start = S(0);  // V_B = V_A + w L at B
  S tension_end = S(0);     // T_A at the platform
  S tension_start = S(0);   // T_B at the pulley
  S tension_lowest = S(0);  // the smallest tension along the span (H where the cable's vertex lies inside)
  Vec3<S> force_end = Vec3<S>::Zero();      // the cable's force on the platform at A (= T_A × its direction at A)
  Vec3<S> force_start = Vec3<S>::Zero();    // the cable's force on the pulley at B; force_end + force_start = −w L up
  Vec3<S> tangent_start = Vec3<S>::Zero();  // the cable's unit direction at B, into the span (towards A)
  // ∂force_end/∂A with B and L fixed (= −∂force_end/∂B = ∂force_start/∂B): minus the cable's stiffness
  // at A; symmetric.
  Mat3<S> force_end_rate = Mat3<S>::Zero();
  Vec3<S> force_end_per_length = Vec3<S>::Zero();    // ∂force_end/∂L
  Vec3<S> force_start_per_length = Vec3<S>::Zero();  // ∂force_start/∂L (= −∂force_end/∂L − w up)
  NewtonReport report;
};

namespace detail {

// asinh(ε)/ε, exact to rounding also near 0 (series to ε⁴: the next term is below 1e-17 there).
template <class S>
S asinhc(const S& e) {
  using std::abs;
  using std::asinh;
  if (abs(e) < S(1e-3)) {
    const S e2 = e * e;
    return S(1) - e2 / S(6) + S(3) * e2 * e2 / S(40);
  }
  return asinh(e) / e;
}

// The span's closed forms at (H, V_A), the weight and the length, and their partials.
template <class S>
struct CatenarySpan {
  S x, z;                     // horizontal and vertical distance A → B
  Eigen::Matrix<S, 2, 2> J;   // ∂(x, z)/∂(H, V_A)
  Eigen::Matrix<S, 2, 1> dL;  // ∂(x, z)/∂L at fixed (H, V_A)
  S t_end, t_start;           // T_A, T_B
};

template <class S>
void catenary_span(const S& H, const S& VA, const S& w, const S& L, const S& ea_inv, CatenarySpan<S>& out) {
  using std::sqrt;
  const S VB = VA + w * L;
  const S a = VB / H, b = VA / H, delta = w * L / H;  // delta = a − b exactly
  const S sa = sqrt(S(1) + a * a), sb = sqrt(S(1) + b * b);
  // c = (a√(1+b²) − b√(1+a²))/(a − b): asinh a − asinh b = asinh(c δ) and g(a) − g(b) = c δ/(sa sb) for
  // g(v) = v/√(1+v²). Written without cancellation: same signs through (a+b)/(a sb + b sa), opposite
  // signs (the terms then add) directly, and its limit 1 at a = b = 0 (a massless horizontal cable).
  S c;
  if (a * b > S(0))
    c = (a + b) / (a * sb + b * sa);
  else if (delta > S(0))
    c = (a * sb - b * sa) / delta;
  else
    c = S(1);
  const S R = c * asinhc(c * delta);  // (asinh a − asinh b)/(a − b): ∫ 1/T ds = (L/H) R
  const S Rg = c / (sa * sb);         // (g(a) − g(b))/(a − b):     ∫ H²/T³ ds = (L/H) Rg
  out.t_end = H * sb;
  out.t_start = H * sa;
  const S v_over_t = (VA + VB) / (out.t_end + out.t_start);  // ∫ V/T ds = L (V_A + V_B)/(T_A + T_B)
  out.x = H * L * ea_inv + L * R;
  out.z = (VA * L + S(0.5) * w * L * L) * ea_inv + L * v_over_t;
  // ∂/∂H and ∂/∂V_A under the integrals: ∫ V²/T³ = (L/H)(R − Rg), ∫ H V/T³ = L v_over_t/(T_A T_B) H.
  const S hv = L * H * v_over_t / (out.t_end * out.t_start);
  out.J(0, 0) = L * ea_inv + (L / H) * (R - Rg);
  out.J(0, 1) = -hv;
  out.J(1, 0) = -hv;
  out.J(1, 1) = L * ea_inv + (L / H) * Rg;
  out.dL(0) = H * ea_inv + H / out.t_start;  // the integrands at s = L
  out.dL(1) = VB * ea_inv + VB / out.t_start;
}

// Newton's problem in (H, V_A), residuals in chord lengths.
template <class S>
struct CatenaryProblem {
  using Vector = Eigen::Matrix<S, 2, 1>;
  using Matrix = Eigen::Matrix<S, 2, 2>;
  S span_x, span_z, w, L, ea_inv, scale;
  CatenarySpan<S> span;
  int size() const { return 2; }
  Status evaluate(const Vector& u, Vector& r, Matrix& J) {
    if (!(u[0] > S(0))) return Status::kSingular;
    catenary_span(u[0], u[1], w, L, ea_inv, span);
    r[0] = (span.x - span_x) * scale;
    r[1] = (span.z - span_z) * scale;
    J = span.J * scale;
    return Status::kOk;
  }
  // H stays positive: a step keeps at least a tenth of it (fraction to the boundary).
  void limit_step(const Vector& u, Vector& du) const {
    if (du[0] < S(0)) {
      const S limit = S(0.9) * u[0] / -du[0];
      if (limit < S(1)) du *= limit;
    }
  }
};

// The first guess (Peyrot and Goulois 1979, as MoorDyn's catenary uses it): the inextensible
// catenary's λ from the length and the chord, λ = √(3((L² − z²)/x² − 1)), or 0.2 when L is not longer
// than the chord; raised to the straight elastic cable's tension when that is larger (a taut cable).
template <class S>
Eigen::Matrix<S, 2, 1> catenary_guess(const S& x, const S& z, const S& w, const S& L, const S& ea) {
  using std::sqrt;
  using std::tanh;
  const S chord = sqrt(x * x + z * z);
  S lambda(0.2);
  if (L > chord) lambda = sqrt(S(3) * ((L * L - z * z) / (x * x) - S(1)));
  if (lambda < S(1e-3)) lambda = S(1e-3);
  Eigen::Matrix<S, 2, 1> u;
  u[0] = w * x / (S(2) * lambda);
  u[1] = S(0.5) * w * (z / tanh(lambda) + L) - w * L;
  if (ea > S(0) && chord > L) {
    const S T = ea * (chord / L - S(1));
    if (T * x / chord > u[0]) {
      u[0] = T * x / chord;
      u[1] = T * z / chord - S(0.5) * w * L;
    }
  }
  return u;
}

}  // namespace detail

// Solves the catenary between `in.start` (B) and `in.end` (A). kInvalidArgument for L ≤ 0, w < 0,
// EA < 0, a zero `up`, or an inextensible cable not longer than its chord (no shape spans it);
// kNotFinite for NaN/Inf; kSingular for a vertical span (H = 0: the catenary degenerates to a plumb
// line, which this parameterisation cannot carry); kSlackCable for a massless cable longer than its
// chord; kNoConvergence if the bounded Newton fails (not seen; options.max_iterations caps it).
template <class S>
Status solve_catenary(const CatenaryInput<S>& in, CatenarySolution<S>& out, const NewtonOptions& options = {}) {
  using std::abs;
  using std::sqrt;
  if (!all_finite(in.start) || !all_finite(in.end) || !all_finite(in.up)) return Status::kNotFinite;
  using std::isfinite;
  if (!isfinite(in.length) || !isfinite(in.weight) || !isfinite(in.ea)) return Status::kNotFinite;
  if (!(in.length > S(0)) || in.weight < S(0) || in.ea < S(0)) return Status::kInvalidArgument;
  const S up_norm = in.up.norm();
  if (!(up_norm > S(0))) return Status::kInvalidArgument;
  const Vec3<S> e_up = in.up / up_norm;
  const Vec3<S> delta = in.start - in.end;  // A → B
  const S z = e_up.dot(delta);
  const Vec3<S> horizontal = delta - z * e_up;
  const S x = horizontal.norm();
  const S chord = delta.norm();
  if (!(x > S(1e-9) * (chord + S(1)))) return Status::kSingular;
  if (in.ea == S(0) && !(in.length > chord)) return Status::kInvalidArgument;
  if (in.weight == S(0) && !(in.length < chord)) return Status::kSlackCable;
  const Vec3<S> e_h = horizontal / x;
  const S ea_inv = in.ea > S(0) ? S(1) / in.ea : S(0);

  detail::CatenaryProblem<S> problem{x, z, in.weight, in.length, ea_inv, S(1) / chord, {}};
  Eigen::Matrix<S, 2, 1> u = detail::catenary_guess(x, z, in.weight, in.length, in.ea);
  const Status st = bounded_newton<S>(problem, u, options, out.report);
  if (st != Status::kOk) return st == Status::kSingular ? Status::kNoConvergence : st;

  const detail::CatenarySpan<S>& sp = problem.span;  // evaluated at the accepted u
  const S H = u[0], VA = u[1], VB = VA + in.weight * in.length;
  out.horizontal = H;
  out.vertical_end = VA;
  out.vertical_start = VB;
  out.tension_end = sp.t_end;
  out.tension_start = sp.t_start;
  // The vertex (V = 0) lies inside the span when V changes sign along it.
  out.tension_lowest = (VA < S(0) && VB > S(0)) ? H : (sp.t_end < sp.t_start ? sp.t_end : sp.t_start);
  out.force_end = H * e_h + VA * e_up;
  out.force_start = -(H * e_h + VB * e_up);
  out.tangent_start = out.force_start / sp.t_start;
  // d(H, V_A) = J⁻¹ (d(x, z) − ∂(x, z)/∂L dL); d e_h = (I − e_h e_hᵀ − e_up e_upᵀ) dΔ / x.
  const Eigen::Matrix<S, 2, 2> Jinv = sp.J.inverse();
  Eigen::Matrix<S, 3, 2> E;
  E.col(0) = e_h;
  E.col(1) = e_up;
  const Mat3<S> P = Mat3<S>::Identity() - e_h * e_h.transpose() - e_up * e_up.transpose();
  const Mat3<S> d_force_d_delta = E * Jinv * E.transpose() + (H / x) * P;
  out.force_end_rate = -d_force_d_delta;
  out.force_end_per_length = -E * (Jinv * sp.dL);
  out.force_start_per_length = -out.force_end_per_length - in.weight * e_up;
  return Status::kOk;
}

}  // namespace cdpr
