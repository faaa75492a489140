// Inverse kinematics of one cable through a swivel pulley (eq. 1-2).
// The swivel axis is the pulley frame's z axis and the cable enters at D along +z. With ρ* = a − d:
//   σ = atan2(y·ρ*, x·ρ*)                    swivel angle
//   u = cosσ x + sinσ y,  w = z × u           D→C direction and pulley-plane normal
//   s = u·ρ*,  h = z·ρ*,  q = h/s
//   ψ = 2 atan(q + sqrt(1 − 2r/s + q²))       tangency angle, solves (s − r) cosψ + h sinψ = r
//   n = cosψ u + sinψ z,  t = sinψ u − cosψ z  C→B direction and cable direction (B→A)
//   b = d + r(u + n)                          exit point, eq. (1)
//   l = ‖a − b‖ + r(π − ψ)                    total length with the wrapped arc, eq. (2)
// ψ < 0 is a wrap beyond π and stays correct: the arc term grows past πr.
#pragma once

#include <cmath>
#include <type_traits>

#include "cdpr/capacity.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

template <class S>
struct CableGeometry {
  Vec3<S> a_prime;  // a′_i = R ᴾa′_i, P→A in the world frame
  Vec3<S> a;        // attachment point A_i
  Vec3<S> u, w, n, t;
  Vec3<S> b;        // exit point B_i
  Vec3<S> rho;      // ρ_i = a_i − b_i
  S psi;            // tangency angle
  S sin_psi;        // sin ψ (used by T_i, eq. 34)
  S rho_norm;       // ‖ρ_i‖, the straight part
  S swivel_offset;  // u·(a − d), the distance of A from the swivel axis (denominator of eq. 34)
  S length;         // l_i
};

// What to compute: everything, or the directions only (t, u, w, n, ‖ρ‖, sin ψ: what Ξ, J and K
// need), leaving ψ and the length unset: the inner stages of an integrator need no lengths, and ψ
// costs the only inverse trigonometric call.
enum class CableOutputs { kAll, kDirections };

// Fills `out` for attachment point `a` (world frame) and its lever `a_prime`.
template <class S>
Status swivel_pulley_kinematics(const CableT<S>& cable, const Vec3<S>& a, const Vec3<S>& a_prime, CableGeometry<S>& out,
                                CableOutputs outputs = CableOutputs::kAll) {
  using std::atan;
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const Vec3<S> rho_star = a - cable.d;
  const S px = cable.x.dot(rho_star);
  const S py = cable.y.dot(rho_star);
  const S s = sqrt(px * px + py * py);  // = u·ρ*, ≥ 0 by the choice of σ
  const S h = cable.z.dot(rho_star);
  const S r = cable.radius;
  // A on (or too near) the swivel axis leaves σ undefined.
  if (!(s > S(1e-9))) return Status::kSingular;
  // Outside the pulley circle of centre (r, 0) in the (u, z) plane, or no tangent exists.
  const S outside = (s - r) * (s - r) + h * h - r * r;
  if (!(outside > S(0))) return Status::kAttachmentInsidePulley;

  out.a = a;
  out.a_prime = a_prime;
  // σ itself is not needed by any equation (swivel_angle() gives it): cos σ, sin σ come from px, py.
  // Two divisions instead of six (a division's latency is a dozen multiplications'; the plant
  // evaluates this for every cable at every RK4 stage).
  const S inv_s = S(1) / s;
  const S cs = px * inv_s, ss = py * inv_s;
  out.u = cs * cable.x + ss * cable.y;
  out.w = cable.z.cross(out.u);
  // tan(ψ/2) = q + sqrt(1 − 2r/s + q²) with q = h/s, and sqrt(·) = sqrt(outside)/s.
  const S half_tangent = (h + sqrt(outside)) * inv_s;
  // cos ψ and sin ψ from the half-angle tangent: no trigonometric call.
  const S tt = half_tangent * half_tangent;
  const S inv_1tt = S(1) / (S(1) + tt);
  const S cp = (S(1) - tt) * inv_1tt, sp = S(2) * half_tangent * inv_1tt;
  out.sin_psi = sp;
  out.n = cp * out.u + sp * cable.z;
  out.t = sp * out.u - cp * cable.z;
  out.b = cable.d + r * (out.u + out.n);
  out.rho = a - out.b;
  out.rho_norm = out.rho.norm();
  out.swivel_offset = s;
  if (outputs == CableOutputs::kAll) {
    // ψ = 2 atan(·): in double through atan (a third of atan2's cost: the cycle's and the dry run's
    // projection call it for every cable of every stage), in the autodiff types through the atan2
    // they all have.
    if constexpr (std::is_same_v<S, double>)
      out.psi = 2.0 * atan(half_tangent);
    else
      out.psi = S(2) * atan2(half_tangent, S(1));
    out.length = out.rho_norm + r * (S(kPi) - out.psi);
  }
  return Status::kOk;
}

// The swivel angle σ_i of eq. (1-2) (for reports: the equations use u_i directly).
template <class S>
S swivel_angle(const CableT<S>& cable, const CableGeometry<S>& g) {
  using std::atan2;
  return atan2(cable.y.dot(g.u), cable.x.dot(g.u));
}

}  // namespace cdpr
