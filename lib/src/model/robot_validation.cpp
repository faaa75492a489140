#include <cmath>

#include <Eigen/Eigenvalues>

#include "cdpr/model/robot.hpp"

namespace cdpr {
namespace {

constexpr double kFrameTolerance = 1e-6;  // orthonormality of pulley frames
constexpr double kDistinctPoints = 1e-6;  // m, two pulleys or attachments closer are one point

using B = RobotBounds;

bool finite(const Vec3<double>& v) {
  return v.allFinite();
}

RobotError error(int cable, const char* key, const char* reason) {
  return RobotError{Status::kInvalidRobot, cable, key, reason};
}

RobotError validate_cable(const Cable& c, int i) {
  if (!finite(c.d)) return error(i, "pulley.d", "is not finite");
  if (!std::isfinite(c.radius)) return error(i, "pulley.radius", "is not finite");
  if (c.radius <= 0.0) return error(i, "pulley.radius", "must be positive");
  if (c.radius < B::kMinRadius || c.radius > B::kMaxRadius)
    return error(i, "pulley.radius", "must be within 0.0001 .. 5 m (millimetres?)");
  if (c.d.norm() > B::kMaxPulleyDistance)
    return error(i, "pulley.d", "is more than 1000 m from the origin (millimetres?)");
  if (!finite(c.x)) return error(i, "pulley.x", "is not finite");
  if (!finite(c.y)) return error(i, "pulley.y", "is not finite");
  if (!finite(c.z)) return error(i, "pulley.z", "is not finite");
  if (std::abs(c.x.norm() - 1.0) > kFrameTolerance) return error(i, "pulley.x", "is not a unit vector");
  if (std::abs(c.y.norm() - 1.0) > kFrameTolerance) return error(i, "pulley.y", "is not a unit vector");
  if (std::abs(c.z.norm() - 1.0) > kFrameTolerance) return error(i, "pulley.z", "is not a unit vector");
  if (std::abs(c.x.dot(c.y)) > kFrameTolerance) return error(i, "pulley.y", "is not orthogonal to pulley.x");
  if (std::abs(c.x.dot(c.z)) > kFrameTolerance || std::abs(c.y.dot(c.z)) > kFrameTolerance)
    return error(i, "pulley.z", "is not orthogonal to pulley.x and pulley.y");
  if ((c.x.cross(c.y) - c.z).norm() > kFrameTolerance)
    return error(i, "pulley.z", "the frame is left-handed (z must equal x cross y)");
  if (!finite(c.attachment)) return error(i, "attachment", "is not finite");
  if (c.attachment.norm() > B::kMaxAttachment)
    return error(i, "attachment", "is more than 1000 m from P (millimetres?)");
  if (!std::isfinite(c.mass_per_length) || c.mass_per_length < 0.0 || c.mass_per_length > B::kMaxMassPerLength)
    return error(i, "mass_per_length", "must be within 0 .. 100 kg/m (0: a massless cable)");
  if (!std::isfinite(c.ea) || c.ea < 0.0 || c.ea > B::kMaxEa)
    return error(i, "ea", "must be within 0 .. 1e11 N (0: not given, an inextensible cable)");
  const WinchParams& w = c.winch;
  if (w.node_id < 1 || w.node_id > 127) return error(i, "winch.node_id", "must be a CANopen node id in 1..127");
  if (!std::isfinite(w.drum_radius) || w.drum_radius <= 0.0)
    return error(i, "winch.drum_radius", "must be positive and finite");
  if (w.drum_radius < B::kMinRadius || w.drum_radius > B::kMaxRadius)
    return error(i, "winch.drum_radius", "must be within 0.0001 .. 5 m (millimetres?)");
  if (!std::isfinite(w.gear_ratio) || w.gear_ratio <= 0.0)
    return error(i, "winch.gear_ratio", "must be positive and finite");
  if (w.gear_ratio < B::kMinGearRatio || w.gear_ratio > B::kMaxGearRatio)
    return error(i, "winch.gear_ratio", "must be within 0.001 .. 10000 (motor turns per drum turn)");
  if (w.counts_per_rev <= 0) return error(i, "winch.counts_per_rev", "must be positive");
  if (w.counts_per_rev > B::kMaxCountsPerRev)
    return error(i, "winch.counts_per_rev", "must be at most 2^30 per motor turn");
  if (w.sign != 1 && w.sign != -1) return error(i, "winch.sign", "must be +1 or -1");
  if (!std::isfinite(w.length_offset)) return error(i, "winch.length_offset", "is not finite");
  if (std::abs(w.length_offset) > B::kMaxLengthOffset)
    return error(i, "winch.length_offset", "must be within -1000 .. 1000 m");
  // 0: not set, the window follows from the winch limits (bus::following_window).
  if (!std::isfinite(w.following_error) || !(w.following_error >= 0.0))
    return error(i, "winch.following_error",
                 "must be a positive length (m), or left out (derived from the winch limits)");
  return {};
}

// The cable's range: its pulley's distance to the farthest other pulley (about the longest it gets).
double cable_range(const Robot& robot, int i) {
  double range = 0.0;
  for (int j = 0; j < robot.n; ++j) range = std::fmax(range, (robot.cables[i].d - robot.cables[j].d).norm());
  return range;
}

// The winch against the robot's size: a following-error window over 10 % of the cable's range
// supervises nothing; a position over the cable's range plus offset must fit the drive's 32 bits.
RobotError check_winch_scale(const Robot& robot, int i) {
  const WinchParams& w = robot.cables[i].winch;
  const double range = cable_range(robot, i);
  if (w.following_error > B::kMaxFollowingShare * range)
    return error(
        i, "winch.following_error",
        "is over 10 % of the cable's range (its pulley's distance to the farthest other pulley): a window that "
        "wide switches following-error supervision off in effect");
  if (std::abs(w.counts_per_metre()) * (range + std::abs(w.length_offset)) > 2147483647.0)
    return error(i, "winch.counts_per_rev",
                 "gear_ratio x counts_per_rev / (2 pi drum_radius) over the cable's range exceeds the drive's 32-bit "
                 "position: lower the resolution");
  return {};
}

}  // namespace

RobotError validate_robot(const Robot& robot) {
  if (robot.n < kMinCables || robot.n > kMaxCables)
    return error(-1, "cables", "an underactuated robot needs 2 to 5 cables");
  if (!std::isfinite(robot.mass)) return error(-1, "platform.mass", "is not finite");
  if (robot.mass <= 0.0) return error(-1, "platform.mass", "must be positive");
  if (robot.mass > B::kMaxMass) return error(-1, "platform.mass", "must be at most 10000 kg (grams?)");
  if (!robot.inertia_com.allFinite()) return error(-1, "platform.inertia_com", "is not finite");
  if ((robot.inertia_com - robot.inertia_com.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * robot.inertia_com.cwiseAbs().maxCoeff())
    return error(-1, "platform.inertia_com", "is not symmetric");
  const Eigen::SelfAdjointEigenSolver<Mat3<double>> principal(robot.inertia_com, Eigen::EigenvaluesOnly);
  const Vec3<double> moments = principal.eigenvalues();  // ascending
  if (principal.info() != Eigen::Success || moments[0] <= 0.0)
    return error(-1, "platform.inertia_com", "is not positive definite");
  if (moments[2] > moments[0] + moments[1] + 1e-9 * moments[2])
    return error(-1, "platform.inertia_com",
                 "is not a physical inertia: the principal moments violate the triangle inequality");
  if (moments[2] > B::kMaxInertia) return error(-1, "platform.inertia_com", "has a principal moment over 1e5 kg m^2");
  if (!finite(robot.com)) return error(-1, "platform.com", "is not finite");
  if (robot.com.norm() > B::kMaxAttachment)
    return error(-1, "platform.com", "is more than 1000 m from P (millimetres?)");
  if (!finite(robot.gravity)) return error(-1, "gravity", "is not finite");
  if (robot.gravity.norm() > B::kMaxGravity) return error(-1, "gravity", "must be at most 100 m/s^2 in magnitude");
  if (!finite(robot.wrench.force)) return error(-1, "platform.wrench.force", "is not finite");
  if (!finite(robot.wrench.point)) return error(-1, "platform.wrench.point", "is not finite");
  if (!finite(robot.wrench.moment)) return error(-1, "platform.wrench.moment", "is not finite");
  if ((robot.gravity * robot.mass + robot.wrench.force).norm() <= 0.0)
    return error(-1, "gravity", "no gravity and no external force: the cables cannot be taut");

  for (int i = 0; i < robot.n; ++i) {
    const RobotError e = validate_cable(robot.cables[i], i);
    if (!e.ok()) return e;
    for (int j = 0; j < i; ++j) {
      if ((robot.cables[i].d - robot.cables[j].d).norm() < kDistinctPoints)
        return error(i, "pulley.d", "coincides with the pulley of an earlier cable");
      if ((robot.cables[i].attachment - robot.cables[j].attachment).norm() < kDistinctPoints)
        return error(i, "attachment", "coincides with the attachment of an earlier cable");
      if (robot.cables[i].winch.node_id == robot.cables[j].winch.node_id)
        return error(i, "winch.node_id", "is used by an earlier cable");
    }
  }
  for (int i = 0; i < robot.n; ++i) {
    const RobotError e = check_winch_scale(robot, i);
    if (!e.ok()) return e;
  }
  return {};
}

}  // namespace cdpr
