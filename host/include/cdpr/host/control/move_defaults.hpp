// How a program plans its goals (MoveDefaults): the one request for a goal of the options and a
// goal over LCM, so a goal sent as a command is planned exactly as the same goal on the command line.
// A plain type of the programs' layer, below host/lcm and host/app (docs/architecture.md).
#pragma once

#include "cdpr/dynamics/cable_elasticity.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/motion/planner.hpp"

namespace cdpr::host {

// How a program plans its goals, whether they come from its options or over LCM: one request for
// both, so a goal sent as a command is planned exactly as the same goal given on the command line.
struct MoveDefaults {
  LawKind law = LawKind::kShaped;
  ShaperKind shaper = ShaperKind::kMulti;
  double T = 1.5, alpha = 0.2;
  double jerk_time = 0.0;   // s: a jerk-limited base law (0: the trapezoid)
  double tolerance = 0.05;  // residual tolerance of the band and EI shapers
  double damping = 0.0;     // the damping ratio the shapers are designed for (as cdpr plan --damping)
  double min_tension = 1.0, hold_time = 2.0;
  double control_period = 1e-3;
  AngleLaw frequency_angle_law = AngleLaw::kHoldMean;  // the authors' sampling (Section VI)
  CableElasticity elasticity;  // the cables the tension prediction assumes (the plant's, from the robot file)
  CoordinateSplit controlled;  // a goal's controlled coordinates (--controlled); n = 0: the robot's default

  MoveRequest request(const Vec6<double>& from, const Vec6<double>& to, const CoordinateSplit& controlled) const {
    MoveRequest req;
    req.from = from;
    req.to = to;
    req.controlled = controlled;
    req.kind = law;
    req.shaper = shaper;
    req.T = T;
    req.alpha = alpha;
    req.jerk_time = jerk_time;
    req.v_tol = tolerance;
    req.zeta = damping;
    req.min_tension = min_tension;
    req.hold_time = hold_time;
    req.control_period = control_period;
    req.frequency_angle_law = frequency_angle_law;
    req.elasticity = elasticity;
    return req;
  }
};

}  // namespace cdpr::host
