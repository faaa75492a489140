// One heavy cable through its swivel pulley (eq. 1-2 with the elastic catenary of
// statics/elastic_catenary.hpp instead of a straight line): given the attachment A and the
// unstretched length l the winch has paid out from D (the pulley arc included), find the exit point B
// where the catenary leaves the pulley along the pulley's tangent, and the forces.
// The exit point follows the cable's tangent at B: B is where the pulley's tangent line through a
// point V on the catenary's tangent at B touches the pulley, i.e. swivel_pulley_kinematics() with V in
// place of A. A fixed point: B → catenary → its tangent at B → V = B + ‖A − B‖ t_B → B. It contracts by
// about r/‖A − B‖ per pass (the pulley radius against the span: 0.003 on the stadium), so a few passes.
// The arc's unstretched length is r(π − ψ)/(1 + T_B/EA) (the arc carries the pulley-end tension).
#pragma once

#include "cdpr/kinematics/swivel_pulley.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/statics/elastic_catenary.hpp"

namespace cdpr {

inline constexpr int kMaxTangentPasses = 30;

template <class S>
struct HeavyCable {
  CableGeometry<S> pulley;       // σ, ψ, B as the catenary's tangent sets them (t: the tangent at B)
  CatenarySolution<S> catenary;  // the span B → A
  S free_length = S(0);          // unstretched length from B to A
  int passes = 0;                // fixed-point passes taken
  // ∂F_A/∂A with the paid-out length fixed and the exit point following (the cable's stiffness at
  // A, negated; symmetric): see heavy_cable_rate().
  Mat3<S> force_end_rate = Mat3<S>::Zero();
};

// The catenary's ∂F_A/∂A (B held) corrected for what follows A at a fixed paid-out length:
// - the swivel: dσ = w·dA/s turns B about the axis by r(1 + cos ψ) dσ along w (eq. 34's
//   sin ψ/(u·(a − d)) term);
// - B's slide along the cable as ψ changes, with the arc's length: they cancel (l is stationary);
// - the arc's stretch: its unstretched length r(π − ψ)/(1 + T_B/EA) gives the span dL = κ dT_B,
//   κ = r(π − ψ)/(EA (1 + T_B/EA)²), and dT_B = −t_Bᵀ K dA + g_L dL (g_L = t_B·∂F_B/∂L); with
//   ∂F_A/∂L = −(1 + T_B/EA) K t_B (the slide's identity) the correction is symmetric.
template <class S>
Mat3<S> heavy_cable_rate(const CableT<S>& cable, const Vec3<S>& a, const HeavyCable<S>& h) {
  const CableGeometry<S>& g = h.pulley;
  const CatenarySolution<S>& c = h.catenary;
  const S swivel = cable.radius * (S(1) + g.n.dot(g.u)) / g.u.dot(a - cable.d);
  const Mat3<S> K = c.force_end_rate * (Mat3<S>::Identity() - swivel * g.w * g.w.transpose());
  if (!(cable.ea > S(0))) return K;
  const S stretch = S(1) + c.tension_start / cable.ea;
  const S kappa = cable.radius * (S(kPi) - g.psi) / (cable.ea * stretch * stretch);
  const S g_L = c.tangent_start.dot(c.force_start_per_length);
  const Vec3<S> tK = K.transpose() * c.tangent_start;  // (t_Bᵀ K)ᵀ
  return K - (kappa / (S(1) - kappa * g_L)) * c.force_end_per_length * tK.transpose();
}

// kNoConvergence when the passes do not settle within kMaxTangentPasses; the catenary's and the
// pulley's statuses otherwise (kAttachmentInsidePulley, kSingular, kInvalidArgument when the paid-out
// length does not reach past the arc).
template <class S>
Status heavy_cable(const CableT<S>& cable, const Vec3<S>& a, const Vec3<S>& a_prime, const S& length,
                   const Vec3<S>& gravity, HeavyCable<S>& out) {
  using std::abs;
  const S g = gravity.norm();
  if (!(g > S(0))) return Status::kInvalidArgument;
  CatenaryInput<S> in;
  in.end = a;
  in.up = -gravity / g;
  in.weight = cable.mass_per_length * g;
  in.ea = cable.ea;
  Vec3<S> toward = a;  // the point the pulley's tangent aims at: first A itself (the straight cable)
  const S tolerance = S(1e-13) * (length + S(1));
  for (int pass = 1; pass <= kMaxTangentPasses; ++pass) {
    Status st = swivel_pulley_kinematics(cable, toward, a_prime, out.pulley);
    if (st != Status::kOk) return st;
    const S arc = cable.radius * (S(kPi) - out.pulley.psi);
    const S stretch = (cable.ea > S(0) && pass > 1) ? S(1) + out.catenary.tension_start / cable.ea : S(1);
    in.start = out.pulley.b;
    in.length = length - arc / stretch;
    if (!(in.length > S(0))) return Status::kInvalidArgument;
    const Vec3<S> previous = pass > 1 ? out.catenary.tangent_start : Vec3<S>::Zero();
    const S previous_length = out.free_length;
    st = solve_catenary(in, out.catenary);
    if (st != Status::kOk) return st;
    out.free_length = in.length;
    out.passes = pass;
    const S span = (a - out.pulley.b).norm();
    // Settled when the tangent and the arc's stretch (the free length) no longer change.
    if (pass > 2 && (out.catenary.tangent_start - previous).norm() * span < tolerance &&
        abs(in.length - previous_length) < tolerance) {
      out.pulley.a = a;  // the geometry's attachment is A again (the passes aimed at V)
      out.pulley.rho = a - out.pulley.b;
      out.pulley.rho_norm = span;
      out.force_end_rate = heavy_cable_rate(cable, a, out);
      return Status::kOk;
    }
    toward = out.pulley.b + span * out.catenary.tangent_start;
  }
  return Status::kNoConvergence;
}

}  // namespace cdpr
