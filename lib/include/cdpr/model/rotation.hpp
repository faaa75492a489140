// Orientation parametrisations: R(ε) and H(ε) of eq. (3), with ω = H(ε) ε̇.
// kXyz is the paper's: xyz Tait-Bryan angles about the moving axes, R = Rx(ε1)·Ry(ε2)·Rz(ε3),
// H = [e_x, Rx e_y, Rx Ry e_z]. kZyx (R = Rz(ε1)·Ry(ε2)·Rx(ε3)) is the second parametrisation,
// whose representation singularity (ε2 = ±π/2) lies elsewhere on SO(3) than kXyz's.
#pragma once

#include <cmath>
#include <type_traits>

#include "cdpr/capacity.hpp"

namespace cdpr {

enum class AngleConvention { kXyz = 0, kZyx = 1 };

// cos and sin of the three angles, evaluated once per pose and shared by R, H and Ḣ.
template <class S>
struct AngleTrig {
  S c[3];
  S s[3];
};

template <class S>
AngleTrig<S> angle_trig(const Vec3<S>& eps) {
  using std::cos;
  using std::sin;
  AngleTrig<S> t;
  for (int k = 0; k < 3; ++k) {
    t.c[k] = cos(eps[k]);
    t.s[k] = sin(eps[k]);
  }
  return t;
}

template <class S>
Mat3<S> rotation_x(const S& c, const S& s) {
  Mat3<S> r;
  r << S(1), S(0), S(0), S(0), c, -s, S(0), s, c;
  return r;
}
template <class S>
Mat3<S> rotation_y(const S& c, const S& s) {
  Mat3<S> r;
  r << c, S(0), s, S(0), S(1), S(0), -s, S(0), c;
  return r;
}
template <class S>
Mat3<S> rotation_z(const S& c, const S& s) {
  Mat3<S> r;
  r << c, -s, S(0), s, c, S(0), S(0), S(0), S(1);
  return r;
}
template <class S>
Mat3<S> rotation_x(const S& a) {
  using std::cos;
  using std::sin;
  return rotation_x(S(cos(a)), S(sin(a)));
}
template <class S>
Mat3<S> rotation_y(const S& a) {
  using std::cos;
  using std::sin;
  return rotation_y(S(cos(a)), S(sin(a)));
}
template <class S>
Mat3<S> rotation_z(const S& a) {
  using std::cos;
  using std::sin;
  return rotation_z(S(cos(a)), S(sin(a)));
}

template <class S>
Mat3<S> rotation_matrix(AngleConvention convention, const AngleTrig<S>& t) {
  if (convention == AngleConvention::kZyx) {
    return rotation_z(t.c[0], t.s[0]) * rotation_y(t.c[1], t.s[1]) * rotation_x(t.c[2], t.s[2]);
  }
  return rotation_x(t.c[0], t.s[0]) * rotation_y(t.c[1], t.s[1]) * rotation_z(t.c[2], t.s[2]);
}
template <class S>
Mat3<S> rotation_matrix(AngleConvention convention, const Vec3<S>& eps) {
  return rotation_matrix(convention, angle_trig(eps));
}

// H(ε) of eq. (3): its columns are the unit vectors of the three successive rotation axes.
template <class S>
Mat3<S> angular_velocity_map(AngleConvention convention, const AngleTrig<S>& t) {
  const S c1 = t.c[0], s1 = t.s[0];
  const S c2 = t.c[1], s2 = t.s[1];
  Mat3<S> h;
  if (convention == AngleConvention::kZyx) {
    // [e_z, Rz e_y, Rz Ry e_x]
    h << S(0), -s1, c1 * c2, S(0), c1, s1 * c2, S(1), S(0), -s2;
  } else {
    // [e_x, Rx e_y, Rx Ry e_z]
    h << S(1), S(0), s2, S(0), c1, -s1 * c2, S(0), s1, c1 * c2;
  }
  return h;
}
template <class S>
Mat3<S> angular_velocity_map(AngleConvention convention, const Vec3<S>& eps) {
  return angular_velocity_map(convention, angle_trig(eps));
}

// Ḣ = dH/dt for the angle rates ε̇ (needed for Ḋ in the internal dynamics, eq. 67).
template <class S>
Mat3<S> angular_velocity_map_rate(AngleConvention convention, const AngleTrig<S>& t, const Vec3<S>& rate) {
  const S c1 = t.c[0], s1 = t.s[0];
  const S c2 = t.c[1], s2 = t.s[1];
  const S d1 = rate[0], d2 = rate[1];
  Mat3<S> h;
  if (convention == AngleConvention::kZyx) {
    h << S(0), -c1 * d1, -s1 * c2 * d1 - c1 * s2 * d2, S(0), -s1 * d1, c1 * c2 * d1 - s1 * s2 * d2, S(0), S(0),
        -c2 * d2;
  } else {
    h << S(0), S(0), c2 * d2, S(0), -s1 * d1, -c1 * c2 * d1 + s1 * s2 * d2, S(0), c1 * d1, -s1 * c2 * d1 - c1 * s2 * d2;
  }
  return h;
}
template <class S>
Mat3<S> angular_velocity_map_rate(AngleConvention convention, const Vec3<S>& eps, const Vec3<S>& rate) {
  return angular_velocity_map_rate(convention, angle_trig(eps), rate);
}

// atan2(y, x) in double through one atan of the smaller ratio and the quadrant (within 2 ulp of
// glibc's correctly rounded atan2, at about a quarter of its cost: the simulation takes the plant's
// angles every cycle); both zero or not finite: atan2 itself. The autodiff types keep their atan2.
template <class S>
S angle_atan2(const S& y, const S& x) {
  using std::atan2;
  if constexpr (std::is_same_v<S, double>) {
    constexpr double kHalfPi = 1.57079632679489661923;
    if (!std::isfinite(x) || !std::isfinite(y) || (x == 0.0 && y == 0.0)) return atan2(y, x);
    if (std::fabs(y) <= std::fabs(x)) {
      const double a = std::atan(y / x);
      return x > 0.0 ? a : a + (std::signbit(y) ? -2.0 * kHalfPi : 2.0 * kHalfPi);
    }
    return (y > 0.0 ? kHalfPi : -kHalfPi) - std::atan(x / y);
  } else {
    return atan2(y, x);
  }
}

// The angles of a rotation matrix in the given convention (the principal branch, |ε2| ≤ π/2).
// Used to move a pose between parametrisations.
template <class S>
Vec3<S> angles_from_rotation(AngleConvention convention, const Mat3<S>& r) {
  using std::sqrt;
  const auto atan2 = [](const S& y, const S& x) { return angle_atan2(y, x); };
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
