// The simulated plant's settings: the cables' elasticity and damping and the platform's structural
// damping. Optional in a robot file (its `sim` section); every program that simulates takes them.
#pragma once

#include <cmath>
#include <string>

#include "cdpr/dynamics/cable_elasticity.hpp"
#include "cdpr/host/error.hpp"

namespace cdpr::host {

// Defaults like the prototype's: its cables are polymer lines (UHMWPE braid) of about 2 mm; an
// effective modulus of 30-40 GPa on roughly 2.5-3 mm² of fibre gives EA ≈ 1e5 N, so k = EA/l ≈
// 7e4 N/m at 1.4 m; the 8 kg platform's elastic modes then lie from about 9 Hz (rocking) to 50 Hz
// (stretching), above its 1-3 Hz pendulum modes. (An estimate, not a measurement: the paper models
// rigid cables.)
// The simulated drives' torque sensing (issue 21): 0x6077 torque actual, in per mille of 0x6076
// rated torque, is the motor torque that holds the cable's tension through the drum and the gear,
// plus the winch's friction (Coulomb and viscous, at the motor), with a current loop's noise, and
// rounded to a per mille as a drive reports it. `sim.drives` in a robot file.
struct DriveTorqueSettings {
  double rated_torque = 2.0;       // N·m, 0x6076 (the prototype's ~1 N·m holding torque is half of it)
  double coulomb_friction = 0.02;  // N·m at the motor, against the motion
  double viscous_friction = 1e-4;  // N·m·s/rad at the motor
  double torque_noise = 2.0;       // per mille of the rated torque, rms
  bool operator==(const DriveTorqueSettings& o) const {
    return rated_torque == o.rated_torque && coulomb_friction == o.coulomb_friction &&
           viscous_friction == o.viscous_friction && torque_noise == o.torque_noise;
  }
};

struct PlantSettings {
  double ea = 1.0e5;               // N, axial stiffness E·A of every cable
  double cable_damping = 0.05;     // damping ratio of each cable's axial mode with the platform mass
  double linear_damping = 0.4;     // N·s/m on v_G (≈ 0.3 % of critical at 1-2 Hz for 8 kg)
  double angular_damping = 0.004;  // N·m·s/rad on ω
  double step_phase = 0.25;        // ω_max·h of the RK4 step
  DriveTorqueSettings drives{};    // what the simulated drives' 0x6077 reports
};

// The cables as the planner's tension prediction assumes them: the plant's.
inline CableElasticity cable_elasticity(const PlantSettings& s) {
  return CableElasticity{s.ea, s.cable_damping};
}

// What is wrong with a set of plant settings ("key: reason"), or "" when nothing is.
inline Error check_plant_settings(const PlantSettings& s) {
  const auto bad = [](const char* key_reason) { return make_error(Status::kInvalidArgument, key_reason); };
  if (!std::isfinite(s.ea) || !(s.ea > 0.0)) return bad("ea: the cables' axial stiffness E*A must be positive (N)");
  if (!std::isfinite(s.cable_damping) || s.cable_damping < 0.0 || s.cable_damping >= 1.0)
    return bad("cable_damping: a damping ratio in [0, 1)");
  if (!std::isfinite(s.linear_damping) || s.linear_damping < 0.0) return bad("platform_damping.linear: >= 0 (N s/m)");
  if (!std::isfinite(s.angular_damping) || s.angular_damping < 0.0)
    return bad("platform_damping.angular: >= 0 (N m s/rad)");
  if (!std::isfinite(s.step_phase) || !(s.step_phase > 0.0) || s.step_phase > 1.0)
    return bad("step_phase: omega_max * h in (0, 1]");
  const DriveTorqueSettings& d = s.drives;
  if (!std::isfinite(d.rated_torque) || !(d.rated_torque > 0.0) || d.rated_torque > 1e4)
    return bad("drives.rated_torque: the motors' rated torque, in (0, 1e4] N m");
  if (!std::isfinite(d.coulomb_friction) || d.coulomb_friction < 0.0 || d.coulomb_friction > d.rated_torque)
    return bad("drives.coulomb_friction: >= 0 and at most the rated torque (N m at the motor)");
  if (!std::isfinite(d.viscous_friction) || d.viscous_friction < 0.0)
    return bad("drives.viscous_friction: >= 0 (N m s/rad at the motor)");
  if (!std::isfinite(d.torque_noise) || d.torque_noise < 0.0 || d.torque_noise > 100.0)
    return bad("drives.torque_noise: in [0, 100] per mille of the rated torque");
  return Error::ok();
}

}  // namespace cdpr::host
