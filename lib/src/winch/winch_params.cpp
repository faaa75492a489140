#include "cdpr/winch/winch_params.hpp"

#include <cmath>

namespace cdpr {

double WinchParams::counts(double length) const {
  return std::round((length - length_offset) * counts_per_metre());
}
double WinchParams::quantized(double length) const {
  return length_offset + counts(length) / counts_per_metre();
}

bool same_winch(const WinchParams& a, const WinchParams& b) {
  return a.node_id == b.node_id && a.drum_radius == b.drum_radius && a.gear_ratio == b.gear_ratio &&
         a.counts_per_rev == b.counts_per_rev && a.sign == b.sign && a.length_offset == b.length_offset &&
         a.following_error == b.following_error && a.quick_stop_option == b.quick_stop_option &&
         a.fault_reaction == b.fault_reaction;
}

}  // namespace cdpr
