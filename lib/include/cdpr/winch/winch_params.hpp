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
  // m: |target − actual| beyond this is a fault (a blocked winch). 0: not set (the robot file has no
  // `following_error`): the window follows from the winch's speed limit and the control period
  // (bus::following_window, docs/control-and-bus.md "The following-error window").
  double following_error = 0.0;
  // What the drive does by itself, written by the master at bring-up (CiA 402): on a quick stop
  // (0x605A) and on a fault, a lost master included (0x605E; 0x6007 = 1 makes the loss a fault).
  // Both ramps are the quick-stop deceleration 0x6085, the winch's acceleration limit in counts/s².
  //   quick_stop_option: 6 slow down on the quick-stop ramp and stay in quick stop active (default),
  //                      2 the same, then switch on disabled; 0 disable the drive at once.
  //   fault_reaction:    2 slow down on the quick-stop ramp, then the fault state (disabled, default);
  //                      0 disable the drive at once (the motor free: only a brake holds the winch).
  // The slow-down ramp (options 1, 5; 0x6084) and the current/voltage limits (3, 4, 7, 8) are not
  // configured by the master and are refused (check_master_config).
  int quick_stop_option = 6;
  int fault_reaction = 2;
  // counts = (l − length_offset) · counts_per_metre(), rounded: the one map of bus::WinchMap.
  double counts_per_metre() const { return sign * gear_ratio * counts_per_rev / (2.0 * kPi * drum_radius); }
  double counts(double length) const;     // rounded to whole counts (not range-checked)
  double quantized(double length) const;  // the length the drive is really sent: whole counts back to metres
};

// Every field equal (the map and the following window): what the generator and the master must share.
bool same_winch(const WinchParams& a, const WinchParams& b);

}  // namespace cdpr
