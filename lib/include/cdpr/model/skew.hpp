// ṽ: the skew-symmetric matrix with ṽ x = v × x (the paper's "~" over a vector).
#pragma once

#include "cdpr/capacity.hpp"

namespace cdpr {

template <class S>
Mat3<S> skew(const Vec3<S>& v) {
  Mat3<S> m;
  m << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return m;
}

}  // namespace cdpr
