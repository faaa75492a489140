// The straight path of the controlled coordinates between two poses, ζ_d(s) = ζ_d,s + s (ζ_d,e − ζ_d,s)
// (eq. 61 with u = s). Controlled angles either follow the same line or are held at their mean:
// the authors' own script for Fig. 6 holds ε3 at its mean along the path while p goes straight.
// Free coordinates are interpolated too, but only as a guess for the equilibrium solver.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"

namespace cdpr {

enum class AngleLaw { kLinear = 0, kHoldMean = 1 };

template <class S>
Vec6<S> straight_path_pose(const Vec6<S>& from, const Vec6<S>& to, const S& s, const CoordinateSplit& controlled,
                           AngleLaw law) {
  Vec6<S> pose = from + s * (to - from);
  if (law == AngleLaw::kHoldMean) {
    for (int k = 0; k < controlled.n; ++k) {
      const int c = controlled.dependent_at(k);
      if (c >= 3) pose[c] = S(0.5) * (from[c] + to[c]);
    }
  }
  return pose;
}

}  // namespace cdpr
