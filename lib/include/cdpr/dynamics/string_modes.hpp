// A heavy cable's own transverse modes, first estimate (issue 37): the taut string's
//   f_k = k/(2 L) √(T/μ),  k = 1, 2, ...
// with L the free span's length, μ its mass per metre and T its mean tension ((T_A + T_B)/2 of the
// catenary). For a cable whose sag is small against its span this is its out-of-plane (swinging)
// family; the in-plane family's symmetric modes sit higher by Irvine's λ² (Irvine and Caughey 1974),
// so these are the lowest. Not a substitute for the lumped cable of the plant, which has both.
#pragma once

#include <cmath>

namespace cdpr {

template <class S>
S taut_string_frequency(int k, const S& length, const S& tension, const S& mass_per_length) {
  using std::sqrt;
  if (!(length > S(0)) || !(tension > S(0)) || !(mass_per_length > S(0)) || k < 1) return S(0);
  return S(k) / (S(2) * length) * sqrt(tension / mass_per_length);
}

}  // namespace cdpr
