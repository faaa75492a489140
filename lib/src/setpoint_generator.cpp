#include "cdpr/motion/setpoint_generator.hpp"

#include <cmath>

#include "cdpr/kinematics/constraint_manifold.hpp"

namespace cdpr {

Status SetpointGenerator::pose_of(double t, Phase phase, const State& x, Vec6<double>& zeta, Vec6<double>& zeta_dot,
                                  VecN<double>& zd_ddot) {
  const CoordinateSplit& c = plan_.controlled;
  const int n = c.n, lambda = 6 - n;
  zeta = last_pose_;
  zeta_dot.setZero();
  for (int j = 0; j < lambda; ++j) {
    zeta[c.free_at(j)] = x.zf[j];
    zeta_dot[c.free_at(j)] = x.zf_dot[j];
  }
  zd_ddot.setZero(n);
  if (phase == Phase::kMoving) {
    const LawSample u = sample_shaped(plan_.motion, t);
    for (int k = 0; k < n; ++k) {
      const int i = c.dependent_at(k);
      const double span = plan_.goal[i] - plan_.start[i];
      zeta[i] = plan_.start[i] + span * u.u;
      zeta_dot[i] = span * u.du;
      zd_ddot[k] = span * u.ddu;
    }
    return Status::kOk;
  }
  // Lengths held: ζ_d on the manifold, ζ̇_d = −J_d⁻¹ J_f ζ̇_f.
  Status st = solve_dependent_coordinates(*robot_, held_lengths_, c, zeta, kin_);
  if (st != Status::kOk) return st;
  Mat6F<double> J_perp, Xi_perp;
  st = free_motion_basis(kin_, c, J_perp, Xi_perp);
  if (st != Status::kOk) return st;
  const Vec6<double> rate = J_perp * x.zf_dot;
  for (int k = 0; k < n; ++k) zeta_dot[c.dependent_at(k)] = rate[c.dependent_at(k)];
  return Status::kOk;
}

Status SetpointGenerator::derivative(double t, Phase phase, const State& x, State& dx, Vec6<double>* zeta_out,
                                     bool tensions, DynamicsOutput* out) {
  Vec6<double> zeta, zeta_dot;
  VecN<double> zd_ddot;
  Status st = pose_of(t, phase, x, zeta, zeta_dot, zd_ddot);
  if (st != Status::kOk) return st;
  DynamicsOutput dyn;
  st = internal_dynamics(*robot_, plan_.controlled,
                         phase == Phase::kMoving ? ControlledMotion::kPrescribed : ControlledMotion::kLengthsHeld, zeta,
                         zeta_dot, zd_ddot, tensions, kin_, dyn);
  if (st != Status::kOk) return st;
  if (!dyn.free_acceleration.allFinite()) return Status::kNotFinite;
  dx.zf = x.zf_dot;
  dx.zf_dot = dyn.free_acceleration;
  if (zeta_out) *zeta_out = zeta;
  if (out) *out = dyn;
  return Status::kOk;
}

Status SetpointGenerator::step() {
  const double t = t_, h = h_;
  State k1, k2, k3, k4, y;
  Status st = derivative(t, phase_, x_, k1, nullptr, false, nullptr);
  if (st != Status::kOk) return st;
  y.zf = x_.zf + 0.5 * h * k1.zf;
  y.zf_dot = x_.zf_dot + 0.5 * h * k1.zf_dot;
  if ((st = derivative(t + 0.5 * h, phase_, y, k2, nullptr, false, nullptr)) != Status::kOk) return st;
  y.zf = x_.zf + 0.5 * h * k2.zf;
  y.zf_dot = x_.zf_dot + 0.5 * h * k2.zf_dot;
  if ((st = derivative(t + 0.5 * h, phase_, y, k3, nullptr, false, nullptr)) != Status::kOk) return st;
  y.zf = x_.zf + h * k3.zf;
  y.zf_dot = x_.zf_dot + h * k3.zf_dot;
  if ((st = derivative(t + h, phase_, y, k4, nullptr, false, nullptr)) != Status::kOk) return st;
  x_.zf += (h / 6.0) * (k1.zf + 2.0 * k2.zf + 2.0 * k3.zf + k4.zf);
  x_.zf_dot += (h / 6.0) * (k1.zf_dot + 2.0 * k2.zf_dot + 2.0 * k3.zf_dot + k4.zf_dot);
  t_ += h;
  // At the end of the move the winches stop: hold the lengths reached.
  if (phase_ == Phase::kMoving && t_ >= plan_.motion.duration() - 1e-12) {
    Vec6<double> zeta, zeta_dot;
    VecN<double> zd_ddot;
    if ((st = pose_of(t_, Phase::kMoving, x_, zeta, zeta_dot, zd_ddot)) != Status::kOk) return st;
    if ((st = compute_pose_kinematics(*robot_, zeta, kin_)) != Status::kOk) return st;
    held_lengths_ = kin_.lengths;
    last_pose_ = zeta;
    phase_ = Phase::kHolding;
  }
  return Status::kOk;
}

Status SetpointGenerator::fill(Setpoint& out, bool tensions) {
  Vec6<double> zeta, zeta_dot;
  VecN<double> zd_ddot;
  Status st;
  DynamicsOutput dyn;
  if (tensions) {
    State dx;
    st = derivative(t_, phase_, x_, dx, nullptr, true, &dyn);
    if (st != Status::kOk) return st;
  }
  st = pose_of(t_, phase_, x_, zeta, zeta_dot, zd_ddot);
  if (st != Status::kOk) return st;
  st = compute_pose_kinematics(*robot_, zeta, kin_);
  if (st != Status::kOk) return st;
  if (phase_ == Phase::kHolding) last_pose_ = zeta;
  out.t = t_;
  out.phase = phase_;
  out.pose = zeta;
  out.pose_rate = zeta_dot;
  out.lengths = phase_ == Phase::kHolding ? held_lengths_ : kin_.lengths;
  out.length_rates = phase_ == Phase::kHolding ? VecN<double>(VecN<double>::Zero(robot_->n))
                                               : VecN<double>(kin_.J * zeta_dot);
  if (tensions) out.tensions = dyn.tensions;
  return Status::kOk;
}

Status SetpointGenerator::start(const Robot& robot, const Plan& plan, TensionPrediction* prediction) {
  phase_ = Phase::kIdle;
  if (plan.controlled.n != robot.n) return Status::kInvalidArgument;
  if (!plan.start.allFinite() || !plan.goal.allFinite()) return Status::kNotFinite;
  if (!(plan.control_period > 0.0) || plan.substeps < 1 || !(plan.hold_time >= 0.0) || !std::isfinite(plan.min_tension))
    return Status::kInvalidArgument;
  if (validate_shaper(plan.motion.shaper, true) != Status::kOk) return Status::kInvalidArgument;
  TrapezoidalLaw check;
  if (make_trapezoid(plan.motion.law.T, plan.motion.law.alpha, check) != Status::kOk) return Status::kInvalidArgument;
  robot_ = &robot;
  plan_ = plan;
  h_ = plan.control_period / plan.substeps;
  const int lambda = 6 - robot.n;

  // Dry run: the whole move and the hold window, tensions at every step.
  TensionPrediction p;
  p.min_tension = VecN<double>::Constant(robot.n, 1e300);
  p.residual_amplitude = VecF<double>::Zero(lambda);
  p.max_length_rate = VecN<double>::Zero(robot.n);
  for (int i = 0; i < robot.n; ++i) p.min_tension_time[i] = 0.0;
  auto arm = [&] {
    t_ = 0.0;
    last_request_ = 0.0;
    phase_ = Phase::kMoving;
    last_pose_ = plan_.start;
    x_.zf.resize(lambda);
    x_.zf_dot = VecF<double>::Zero(lambda);
    for (int j = 0; j < lambda; ++j) x_.zf[j] = plan_.start[plan_.controlled.free_at(j)];
  };
  arm();
  const double end = plan.motion.duration() + plan.hold_time;
  const long steps = static_cast<long>(std::ceil(end / h_ - 1e-9));
  Status st = Status::kOk;
  for (long s = 0; s <= steps && st == Status::kOk; ++s) {
    if (s > 0) st = step();
    if (st != Status::kOk) break;
    State dx;
    DynamicsOutput dyn;
    st = derivative(t_, phase_, x_, dx, nullptr, true, &dyn);
    if (st != Status::kOk) break;
    if (phase_ == Phase::kMoving) {
      // kin_ is at this state already (derivative() just evaluated it); only the rates are needed.
      Vec6<double> zeta, zeta_dot;
      VecN<double> zd_ddot;
      if (pose_of(t_, phase_, x_, zeta, zeta_dot, zd_ddot) == Status::kOk) {
        const VecN<double> rate = kin_.J * zeta_dot;
        for (int i = 0; i < robot.n; ++i) p.max_length_rate[i] = std::fmax(p.max_length_rate[i], std::fabs(rate[i]));
      }
    }
    for (int i = 0; i < robot.n; ++i) {
      if (dyn.tensions[i] < p.min_tension[i]) {
        p.min_tension[i] = dyn.tensions[i];
        p.min_tension_time[i] = t_;
      }
    }
    if (phase_ == Phase::kHolding) {
      for (int j = 0; j < lambda; ++j)
        p.residual_amplitude[j] =
            std::fmax(p.residual_amplitude[j], std::fabs(x_.zf[j] - plan_.goal[plan_.controlled.free_at(j)]));
    }
    p.steps = static_cast<int>(s);
  }
  for (int i = 0; i < robot.n; ++i) {
    if (p.worst_cable < 0 || p.min_tension[i] < p.min_tension[p.worst_cable]) p.worst_cable = i;
  }
  p.worst_time = p.worst_cable >= 0 ? p.min_tension_time[p.worst_cable] : 0.0;
  if (prediction) *prediction = p;
  if (st != Status::kOk) {
    phase_ = Phase::kIdle;
    return st;
  }
  if (p.min_tension[p.worst_cable] < plan.min_tension) {
    phase_ = Phase::kIdle;
    return Status::kSlackCable;
  }
  arm();
  return Status::kOk;
}

Status SetpointGenerator::update(double t, Setpoint& out) {
  if (phase_ == Phase::kIdle) return Status::kInvalidArgument;
  // A clock fault is a fault: stop rather than guess.
  if (!std::isfinite(t)) {
    phase_ = Phase::kIdle;
    return Status::kNotFinite;
  }
  if (t < last_request_ - 1e-12) {  // time does not run backwards
    phase_ = Phase::kIdle;
    return Status::kInvalidArgument;
  }
  last_request_ = t;
  int steps = 0;
  while (t_ + 0.5 * h_ <= t) {
    if (++steps > kMaxStepsPerUpdate) {
      phase_ = Phase::kIdle;
      return Status::kInvalidArgument;  // a jump the cycle cannot cover
    }
    const Status st = step();
    if (st != Status::kOk) {
      phase_ = Phase::kIdle;
      return st;
    }
  }
  Setpoint s;
  const Status st = fill(s, plan_.stream_tensions);
  if (st != Status::kOk) {
    phase_ = Phase::kIdle;
    return st;
  }
  out = s;
  return Status::kOk;
}

}  // namespace cdpr
