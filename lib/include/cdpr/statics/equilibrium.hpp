// The direct geometrico-static problem: a pose where the platform rests with all cables taut.
//   (a) from cable lengths l and a guess: unknowns ζ (6) and τ (n);
//       equations l(ζ) − l = 0 (eq. 2) and Ξᵀτ − f = 0 (eq. 24 at rest).
//   (b) from the controlled (dependent) coordinates ζ_d: unknowns ζ_f (λ) and τ (n);
//       equations Ξᵀτ − f = 0. The cable lengths then follow by inverse kinematics.
// Both Jacobians are analytic: ∂l/∂ζ = J (eq. 7), ∂(Ξᵀτ − f)/∂ζ = (K + Q) D (eq. 36, 38), ∂/∂τ = Ξᵀ.
// Tensions are scaled by the applied force W = ‖m g + φ‖ so that both blocks are O(1).
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/statics/geometric_stiffness.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/solver/bounded_newton.hpp"
#include "cdpr/statics/cable_tensions.hpp"
#include "cdpr/statics/external_wrench.hpp"

namespace cdpr {

inline constexpr double kMaxAngleStep = 0.3;  // rad per Newton step: stays in one basin
// Tensions stay strictly positive along the iteration (fraction-to-the-boundary rule of interior-point
// methods), so Newton cannot converge onto an equilibrium that needs a pushing cable.
inline constexpr double kFractionToBoundary = 0.9;
inline constexpr double kTensionFloor = 1e-3;  // initial scaled tension when least squares gives ≤ 0

template <class S>
struct Equilibrium {
  Vec6<S> pose;
  VecN<S> tensions;
  NewtonReport report;
};

namespace detail {

template <class S>
S force_scale(const RobotT<S>& robot) {
  return (robot.mass * robot.gravity + robot.wrench.force).norm();
}

// Scales dx so that the tensions x[offset..offset+n) keep at least (1 − kFractionToBoundary) of their value.
template <class S>
void keep_tensions_positive(const VecU<S>& x, VecU<S>& dx, int offset, int n) {
  S alpha(1);
  for (int i = offset; i < offset + n; ++i) {
    if (dx[i] < S(0)) {
      const S limit = S(kFractionToBoundary) * x[i] / -dx[i];
      if (limit < alpha) alpha = limit;
    }
  }
  dx *= alpha;
}

template <class S>
void start_tensions(VecN<S>& tau_scaled) {
  for (int i = 0; i < tau_scaled.size(); ++i) {
    if (!(tau_scaled[i] > S(kTensionFloor))) tau_scaled[i] = S(kTensionFloor);
  }
}

template <class S>
void cap_angles(VecU<S>& dx, const int* angle_rows, int count) {
  using std::abs;
  S largest(0);
  for (int k = 0; k < count; ++k) largest = abs(dx[angle_rows[k]]) > largest ? abs(dx[angle_rows[k]]) : largest;
  if (largest > S(kMaxAngleStep)) dx *= S(kMaxAngleStep) / largest;
}

// Rows 0..5 of the wrench residual (Ξᵀτ̂ − f/W) and its ζ-Jacobian (K(τ̂) + Q/W) D.
template <class S>
void wrench_residual(const RobotT<S>& robot, const PoseKinematics<S>& kin, const VecN<S>& tau_scaled, S W,
                     Vec6<S>& residual, Mat6<S>& d_residual_d_zeta) {
  residual = kin.Xi.transpose() * tau_scaled - external_wrench(robot, kin.R) / W;
  Mat6<S> KQ = geometric_stiffness(kin, tau_scaled);
  KQ.template bottomRightCorner<3, 3>() += load_stiffness_block(robot, kin.R) / W;
  d_residual_d_zeta = KQ * twist_map(kin.H);
}

template <class S>
struct LengthsProblem {
  const RobotT<S>& robot;
  const VecN<S>& target;
  PoseKinematics<S>& kin;
  S W;
  int size() const { return 6 + robot.n; }
  Status evaluate(const VecU<S>& x, VecU<S>& r, MatUU<S>& J) {
    const int n = robot.n;
    const Status st = compute_pose_kinematics(robot, Vec6<S>(x.template head<6>()), kin);
    if (st != Status::kOk) return st;
    const VecN<S> tau = x.tail(n);
    Vec6<S> rw;
    Mat6<S> Jw;
    wrench_residual(robot, kin, tau, W, rw, Jw);
    r.head(n) = kin.lengths - target;
    r.segment(n, 6) = rw;
    J.setZero(6 + n, 6 + n);
    J.topLeftCorner(n, 6) = kin.J;
    J.block(n, 0, 6, 6) = Jw;
    J.block(n, 6, 6, n) = kin.Xi.transpose();
    return Status::kOk;
  }
  void limit_step(const VecU<S>& x, VecU<S>& dx) const {
    static constexpr int kAngles[3] = {3, 4, 5};
    cap_angles(dx, kAngles, 3);
    keep_tensions_positive(x, dx, 6, robot.n);
  }
};

template <class S>
struct ControlledProblem {
  const RobotT<S>& robot;
  const CoordinateSplit& split;  // dependent = controlled, held at the values in `zeta`
  Vec6<S>& zeta;
  PoseKinematics<S>& kin;
  S W;
  int size() const { return 6; }
  Status evaluate(const VecU<S>& x, VecU<S>& r, MatUU<S>& J) {
    const int n = robot.n, lambda = 6 - n;
    Vec6<S> z = zeta;
    for (int j = 0; j < lambda; ++j) z[split.free_at(j)] = x[j];
    const Status st = compute_pose_kinematics(robot, z, kin);
    if (st != Status::kOk) return st;
    const VecN<S> tau = x.tail(n);
    Vec6<S> rw;
    Mat6<S> Jw;
    wrench_residual(robot, kin, tau, W, rw, Jw);
    r = rw;
    J.resize(6, 6);
    for (int j = 0; j < lambda; ++j) J.col(j) = Jw.col(split.free_at(j));
    J.rightCols(n) = kin.Xi.transpose();
    return Status::kOk;
  }
  void limit_step(const VecU<S>& x, VecU<S>& dx) const {
    int rows[kMaxFree];
    int count = 0;
    for (int j = 0; j < 6 - robot.n; ++j) {
      if (split.free_at(j) >= 3) rows[count++] = j;
    }
    cap_angles(dx, rows, count);
    keep_tensions_positive(x, dx, 6 - robot.n, robot.n);
  }
};

// After Newton: on success the tensions are positive by construction; on failure, an iterate pinned
// against τ = 0 means no taut equilibrium is near: that is a slack cable, not just non-convergence.
template <class S>
Status finish(Status newton, const RobotT<S>& robot, const PoseKinematics<S>& kin, const VecU<S>& x, int tension_offset,
              S W, const NewtonReport& report, Equilibrium<S>& out) {
  out.pose = kin.zeta;
  out.tensions = x.segment(tension_offset, robot.n) * W;
  out.report = report;
  if (newton == Status::kOk) {
    for (int i = 0; i < robot.n; ++i) {
      if (!(out.tensions[i] > S(0))) return Status::kSlackCable;
    }
    return Status::kOk;
  }
  if (newton == Status::kNoConvergence || newton == Status::kSingular) {
    for (int i = 0; i < robot.n; ++i) {
      if (x[tension_offset + i] < S(10 * kTensionFloor)) return Status::kSlackCable;
    }
  }
  return newton;
}

}  // namespace detail

// (a) Equilibrium from cable lengths, starting at `guess`. On kOk (and on kSlackCable, for
// diagnosis) `out` and `kin` describe the pose found.
template <class S>
Status equilibrium_from_lengths(const RobotT<S>& robot, const VecN<S>& lengths, const Vec6<S>& guess,
                                const NewtonOptions& options, Equilibrium<S>& out, PoseKinematics<S>& kin) {
  if (lengths.size() != robot.n) return Status::kInvalidArgument;
  if (!all_finite(lengths) || !all_finite(guess)) return Status::kNotFinite;
  for (int i = 0; i < robot.n; ++i) {
    if (!(lengths[i] > S(0))) return Status::kInvalidArgument;
  }
  const S W = detail::force_scale(robot);
  Status st = compute_pose_kinematics(robot, guess, kin);
  if (st != Status::kOk) return st;
  VecN<S> tau;
  st = rest_tensions(robot, kin, tau);
  if (st != Status::kOk) return st;
  VecU<S> x(6 + robot.n);
  x.template head<6>() = guess;
  VecN<S> tau_scaled = tau / W;
  detail::start_tensions(tau_scaled);
  x.tail(robot.n) = tau_scaled;
  detail::LengthsProblem<S> problem{robot, lengths, kin, W};
  NewtonReport report;
  st = bounded_newton<S>(problem, x, options, report);
  if (kin.n == 0) return st;  // failed before any pose was evaluated
  return detail::finish(st, robot, kin, x, 6, W, report, out);
}

// (b) Equilibrium with the controlled coordinates ζ[split.dependent_at(k)] held at their values in
// `pose`; the free ones start from their values in `pose`.
template <class S>
Status equilibrium_from_controlled(const RobotT<S>& robot, const CoordinateSplit& controlled, const Vec6<S>& pose,
                                   const NewtonOptions& options, Equilibrium<S>& out, PoseKinematics<S>& kin) {
  if (controlled.n != robot.n) return Status::kInvalidArgument;
  if (!all_finite(pose)) return Status::kNotFinite;
  const S W = detail::force_scale(robot);
  Status st = compute_pose_kinematics(robot, pose, kin);
  if (st != Status::kOk) return st;
  VecN<S> tau;
  st = rest_tensions(robot, kin, tau);
  if (st != Status::kOk) return st;
  const int lambda = 6 - robot.n;
  VecU<S> x(6);
  for (int j = 0; j < lambda; ++j) x[j] = pose[controlled.free_at(j)];
  VecN<S> tau_scaled = tau / W;
  detail::start_tensions(tau_scaled);
  x.tail(robot.n) = tau_scaled;
  Vec6<S> zeta = pose;
  detail::ControlledProblem<S> problem{robot, controlled, zeta, kin, W};
  NewtonReport report;
  st = bounded_newton<S>(problem, x, options, report);
  if (kin.n == 0) return st;
  return detail::finish(st, robot, kin, x, lambda, W, report, out);
}

}  // namespace cdpr
