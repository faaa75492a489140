// One dispatch from the robot's run-time cable count to code whose sizes are fixed at compile time
// (the cycle's internal dynamics, the dry run's projection and elastic filter): Eigen unrolls and
// vectorises fixed sizes, and the fixed-capacity dynamic ones it cannot.
#pragma once

#include <type_traits>

#include "cdpr/capacity.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

// f(std::integral_constant<int, N>{}) at N = n, or kInvalidArgument for a count no robot has.
template <class F>
Status at_cable_count(int n, F&& f) {
  static_assert(kMinCables == 2 && kMaxCables == 5, "one route per cable count");
  switch (n) {
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 5:
      return f(std::integral_constant<int, 5>{});
    default:
      return Status::kInvalidArgument;
  }
}

}  // namespace cdpr
