// Orientation parametrisations: R(ε) and H(ε) of eq. (3), with ω = H(ε) ε̇.
// kXyz is the paper's: xyz Tait-Bryan angles about the moving axes, R = Rx(ε1)·Ry(ε2)·Rz(ε3),
// H = [e_x, Rx e_y, Rx Ry e_z]. kZyx (R = Rz(ε1)·Ry(ε2)·Rx(ε3)) is the second parametrisation,
// whose representation singularity (ε2 = ±π/2) lies elsewhere on SO(3) than kXyz's.
#pragma once

#include <cmath>

#include "cdpr/capacity.hpp"

namespace cdpr {

enum class AngleConvention { kXyz = 0, kZyx = 1 };

template <class S>
Mat3<S> rotation_x(const S& a) {
  using std::cos; using std::sin;
  Mat3<S> r;
  r << S(1), S(0), S(0), S(0), cos(a), -sin(a), S(0), sin(a), cos(a);
  return r;
}
template <class S>
Mat3<S> rotation_y(const S& a) {
  using std::cos; using std::sin;
  Mat3<S> r;
  r << cos(a), S(0), sin(a), S(0), S(1), S(0), -sin(a), S(0), cos(a);
  return r;
}
template <class S>
Mat3<S> rotation_z(const S& a) {
  using std::cos; using std::sin;
  Mat3<S> r;
  r << cos(a), -sin(a), S(0), sin(a), cos(a), S(0), S(0), S(0), S(1);
  return r;
}

template <class S>
Mat3<S> rotation_matrix(AngleConvention convention, const Vec3<S>& eps) {
  if (convention == AngleConvention::kZyx) {
    return rotation_z(eps[0]) * rotation_y(eps[1]) * rotation_x(eps[2]);
  }
  return rotation_x(eps[0]) * rotation_y(eps[1]) * rotation_z(eps[2]);
}

// H(ε) of eq. (3): its columns are the unit vectors of the three successive rotation axes.
template <class S>
Mat3<S> angular_velocity_map(AngleConvention convention, const Vec3<S>& eps) {
  using std::cos; using std::sin;
  const S c1 = cos(eps[0]), s1 = sin(eps[0]);
  const S c2 = cos(eps[1]), s2 = sin(eps[1]);
  Mat3<S> h;
  if (convention == AngleConvention::kZyx) {
    // [e_z, Rz e_y, Rz Ry e_x]
    h << S(0), -s1, c1 * c2,
         S(0), c1, s1 * c2,
         S(1), S(0), -s2;
  } else {
    // [e_x, Rx e_y, Rx Ry e_z]
    h << S(1), S(0), s2,
         S(0), c1, -s1 * c2,
         S(0), s1, c1 * c2;
  }
  return h;
}

// Ḣ = dH/dt for the angle rates ε̇ (needed for Ḋ in the internal dynamics, eq. 67).
template <class S>
Mat3<S> angular_velocity_map_rate(AngleConvention convention, const Vec3<S>& eps, const Vec3<S>& rate) {
  using std::cos; using std::sin;
  const S c1 = cos(eps[0]), s1 = sin(eps[0]);
  const S c2 = cos(eps[1]), s2 = sin(eps[1]);
  const S d1 = rate[0], d2 = rate[1];
  Mat3<S> h;
  if (convention == AngleConvention::kZyx) {
    h << S(0), -c1 * d1, -s1 * c2 * d1 - c1 * s2 * d2,
         S(0), -s1 * d1, c1 * c2 * d1 - s1 * s2 * d2,
         S(0), S(0), -c2 * d2;
  } else {
    h << S(0), S(0), c2 * d2,
         S(0), -s1 * d1, -c1 * c2 * d1 + s1 * s2 * d2,
         S(0), c1 * d1, -s1 * c2 * d1 - c1 * s2 * d2;
  }
  return h;
}

// The angles of a rotation matrix in the given convention (the principal branch, |ε2| ≤ π/2).
// Used to move a pose between parametrisations.
template <class S>
Vec3<S> angles_from_rotation(AngleConvention convention, const Mat3<S>& r) {
  using std::atan2; using std::sqrt;
  Vec3<S> e;
  if (convention == AngleConvention::kZyx) {
    e[0] = atan2(r(1, 0), r(0, 0));
    e[1] = atan2(-r(2, 0), sqrt(r(2, 1) * r(2, 1) + r(2, 2) * r(2, 2)));
    e[2] = atan2(r(2, 1), r(2, 2));
  } else {
    e[0] = atan2(-r(1, 2), r(2, 2));
    e[1] = atan2(r(0, 2), sqrt(r(0, 0) * r(0, 0) + r(0, 1) * r(0, 1)));
    e[2] = atan2(-r(0, 1), r(0, 0));
  }
  return e;
}

}  // namespace cdpr
