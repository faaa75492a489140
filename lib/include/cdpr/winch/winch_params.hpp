// One winch: cable length <-> drive position counts. Its own module, below both the robot description
// (model: each cable has a winch) and the bus (bus::WinchMap maps through it), so that the bus does not
// include the model. One definition of the map, used by the setpoint generator (which quantises what
// it sends) and the drive master (which sends it): control::WinchController::init refuses two that
// disagree.
#pragma once

#include "cdpr/capacity.hpp"

namespace cdpr {

struct WinchParams {
  int node_id = 1;             // CANopen node id, 1..127
  double drum_radius = 0.02;   // m
  double gear_ratio = 1.0;     // motor turns per drum turn
  int counts_per_rev = 4096;   // encoder counts per motor turn
  int sign = 1;                // +1: positive counts lengthen the cable
  double length_offset = 0.0;  // m, cable length at zero counts
  // m: |target − actual| beyond this is a fault (a blocked winch). A CSP drive trails its newest target
  // by about 2 v T (it interpolates over one period, reported one period late): 5.6 mm at 1.4 m/s, 500 Hz.
  double following_error = 0.02;
  // counts = (l − length_offset) · counts_per_metre(), rounded: the one map of bus::WinchMap.
  double counts_per_metre() const { return sign * gear_ratio * counts_per_rev / (2.0 * kPi * drum_radius); }
  double counts(double length) const;     // rounded to whole counts (not range-checked)
  double quantized(double length) const;  // the length the drive is really sent: whole counts back to metres
};

// Every field equal (the map and the following window): what the generator and the master must share.
bool same_winch(const WinchParams& a, const WinchParams& b);

}  // namespace cdpr
