#include "cdpr/motion/setpoint_generator.hpp"

#include <cmath>
#include <limits>

#include "cdpr/kinematics/constraint_manifold.hpp"
#include "cdpr/kinematics/platform_origin.hpp"
#include "cdpr/solver/dense_solve.hpp"

namespace cdpr {

Status SetpointGenerator::pose_of(double t, double accel_t, Phase phase, const State& x, Vec6<double>& zeta,
                                  Vec6<double>& zeta_dot, VecN<double>& zd_ddot, Mat6F<double>& J_perp,
                                  Mat6F<double>& Xi_perp) {
  const CoordinateSplit& c = plan_.controlled;
  const int n = c.n, lambda = 6 - n;
  // The warm start of the projection below (the law's phase ignores it): the last output pose carried
  // to t along its rate and acceleration, then moved along J⊥ to this stage's ζ_f (an integrator's
  // stage is off the trajectory by O(h²) in ζ_f). Its residual, O(h³) in time and O(Δζ_f²), is
  // within Newton's tolerance in most stages of an arrival and a hold: no Newton step, one
  // kinematics instead of two. (Without J⊥ yet, the first-order guess: one step.)
  const double dt = t - last_pose_t_;
  const bool second_order = last_J_perp_.cols() == lambda;
  zeta = last_pose_ + dt * last_pose_rate_;
  if (second_order) {
    zeta += (0.5 * dt * dt) * last_pose_accel_;
    VecF<double> to_stage(lambda);
    for (int j = 0; j < lambda; ++j) to_stage[j] = x.zf[j] - zeta[c.free_at(j)];
    zeta += last_J_perp_ * to_stage;
  }
  zeta_dot.setZero();
  for (int j = 0; j < lambda; ++j) {
    zeta[c.free_at(j)] = x.zf[j];
    zeta_dot[c.free_at(j)] = x.zf_dot[j];
  }
  zd_ddot.setZero(n);
  if (phase == Phase::kMoving) {
    const LawSample u = law_piece_.sample(plan_.motion, corners_, t, accel_t);
    for (int k = 0; k < n; ++k) {
      const int i = c.dependent_at(k);
      const double span = goal_c_[i] - start_c_[i];
      zeta[i] = start_c_[i] + span * u.u;
      zeta_dot[i] = span * u.du;
      zd_ddot[k] = span * u.ddu;
    }
    return Status::kOk;
  }
  // Lengths prescribed (the arrival ramp, then held): ζ_d on the manifold l(ζ) = l(t), and
  // ζ̇_d = J_d⁻¹(l̇ − J_f ζ̇_f); `zd_ddot` returns l̈ for the dynamics.
  VecN<double> lengths, rates;
  arrival_at(t, accel_t, lengths, rates, zd_ddot);
  NewtonOptions newton;
  newton.polish = false;  // warm-started: the tolerance (1e-11 m) is reached in one step, at ~1e-14
  Status st = solve_dependent_coordinates(robot_, lengths, c, zeta, kin_, newton);
  if (st != Status::kOk) return st;
  st = free_motion_basis(kin_, c, J_perp, Xi_perp);
  if (st != Status::kOk) return st;
  const Vec6<double> rate = J_perp * x.zf_dot;
  VecN<double> from_lengths = VecN<double>::Zero(n);  // J_d⁻¹ l̇
  if (phase == Phase::kArriving) {
    MatNN<double> Jd(n, n);
    for (int k = 0; k < n; ++k) Jd.col(k) = kin_.J.col(c.dependent_at(k));
    if (!solve_small(Jd, rates, from_lengths)) return Status::kSingular;
  }
  for (int k = 0; k < n; ++k) zeta_dot[c.dependent_at(k)] = rate[c.dependent_at(k)] + from_lengths[k];
  return Status::kOk;
}

void SetpointGenerator::arrival_at(double t, double accel_t, VecN<double>& lengths, VecN<double>& rates,
                                   VecN<double>& accel) const {
  const double d = arrival_duration_;
  const double tau = t - arrival_t0_ < d ? (t - arrival_t0_ > 0.0 ? t - arrival_t0_ : 0.0) : d;
  const bool ramping = accel_t - arrival_t0_ < d;
  lengths = arrival_lengths_;
  rates.setZero(arrival_lengths_.size());
  accel.setZero(arrival_lengths_.size());
  if (!(d > 0.0)) return;
  for (int i = 0; i < arrival_lengths_.size(); ++i) {
    const double r = arrival_rates_[i], a = -r / d;  // common duration, each cable its own deceleration
    lengths[i] += r * tau + 0.5 * a * tau * tau;
    rates[i] = r + a * tau;
    accel[i] = ramping ? a : 0.0;
  }
}

Status SetpointGenerator::arrive() {
  // kin_ and now_ may not be at this state: evaluate the pose and its rates under the law.
  Vec6<double> zeta, zeta_dot;
  VecN<double> zd_ddot;
  Mat6F<double> J_perp, Xi_perp;
  Status st = pose_of(t_, t_, Phase::kMoving, x_, zeta, zeta_dot, zd_ddot, J_perp, Xi_perp);
  if (st == Status::kOk) st = compute_pose_kinematics(robot_, zeta, kin_);
  if (st != Status::kOk) return st;
  arrival_t0_ = t_;
  arrival_lengths_ = kin_.lengths;
  arrival_rates_ = kin_.J * zeta_dot;
  const double fastest = arrival_rates_.cwiseAbs().maxCoeff();
  arrival_duration_ = plan_.arrival_deceleration > 0.0 ? fastest / plan_.arrival_deceleration : 0.0;
  last_pose_ = zeta;
  last_pose_rate_ = zeta_dot;
  last_pose_t_ = t_;
  last_J_perp_.resize(6, 0);  // the law's acceleration ends here: the first guess is first-order
  phase_ = arrival_duration_ > 0.0 ? Phase::kArriving : Phase::kHolding;
  return Status::kOk;
}

double SetpointGenerator::next_corner(double t) {
  if (phase_ == Phase::kMoving) return corners_.next(t);
  if (phase_ == Phase::kArriving && arrival_t0_ + arrival_duration_ > t + 1e-12) return arrival_t0_ + arrival_duration_;
  return kNoStop;
}

Status SetpointGenerator::evaluate(double t, double accel_t, Phase phase, const State& x, bool output, Evaluation& e) {
  VecN<double> zd_ddot;
  Mat6F<double> J_perp, Xi_perp;
  Status st = pose_of(t, accel_t, phase, x, e.zeta, e.zeta_dot, zd_ddot, J_perp, Xi_perp);
  if (st != Status::kOk) return st;
  const bool tensions = output && (dry_run_ || plan_.stream_tensions);
  DynamicsOutput dyn;
  if (phase == Phase::kMoving) {
    st = internal_dynamics(robot_, plan_.controlled, ControlledMotion::kPrescribed, e.zeta, e.zeta_dot, zd_ddot,
                           tensions, kin_, dyn, output ? CableOutputs::kAll : CableOutputs::kDirections);
  } else {  // the projection left kin_ and the bases at this pose
    st = internal_dynamics_at(robot_, plan_.controlled, ControlledMotion::kLengthsPrescribed, e.zeta_dot, zd_ddot,
                              tensions, kin_, J_perp, Xi_perp, dyn);
  }
  if (st != Status::kOk) return st;
  if (!dyn.free_acceleration.allFinite()) return Status::kNotFinite;
  e.dx.zf = x.zf_dot;
  e.dx.zf_dot = dyn.free_acceleration;
  if (output) {
    // kin_ is at this pose: the lengths and rates need no second inverse kinematics.
    if (phase != Phase::kMoving) {
      VecN<double> accel;
      arrival_at(t, accel_t, e.lengths, e.length_rates, accel);
      last_pose_ = e.zeta;
      last_pose_rate_ = e.zeta_dot;
      last_pose_t_ = t;
      for (int j = 0; j < dyn.free_acceleration.size(); ++j)
        last_pose_accel_[plan_.controlled.free_at(j)] = dyn.free_acceleration[j];
      for (int k = 0; k < dyn.controlled_acceleration.size(); ++k)
        last_pose_accel_[plan_.controlled.dependent_at(k)] = dyn.controlled_acceleration[k];
      last_J_perp_ = J_perp;
    } else {
      e.lengths = kin_.lengths;
      e.length_rates = kin_.J * e.zeta_dot;
    }
    if (tensions)
      e.tensions = dyn.tensions;
    else
      e.tensions.resize(0);
    e.R = kin_.R;
    e.H = kin_.H;
    if (dry_run_) e.Xi = kin_.Xi;
  }
  return Status::kOk;
}

double SetpointGenerator::accel_time_after(double t) {
  const double next = next_corner(t);
  return t + 0.5 * (next - t < h_ ? next - t : h_);
}

// The output at (t_, x_), with the law's acceleration of the piece that starts there: it is also
// the first stage of the next piece.
Status SetpointGenerator::output_at_now() {
  return evaluate(t_, accel_time_after(t_), phase_, x_, true, now_);
}

// One Bogacki–Shampine 3(2) step from (t_, x_) to (b, ·), within which ζ̈_d is constant. Its first
// stage is the cached evaluation now_; its last stage, at the new state, becomes now_.
Status SetpointGenerator::piece(double b) {
  const double t = t_, h = b - t_;
  const State& k1 = now_.dx;
  Evaluation k2, k3;
  State y;
  y.zf = x_.zf + 0.5 * h * k1.zf;
  y.zf_dot = x_.zf_dot + 0.5 * h * k1.zf_dot;
  // Inside the piece ü is constant: the stages sample it where they are.
  Status st = evaluate(t + 0.5 * h, t + 0.5 * h, phase_, y, false, k2);
  if (st != Status::kOk) return diverged(y, t + 0.5 * h, st);
  y.zf = x_.zf + 0.75 * h * k2.dx.zf;
  y.zf_dot = x_.zf_dot + 0.75 * h * k2.dx.zf_dot;
  if ((st = evaluate(t + 0.75 * h, t + 0.75 * h, phase_, y, false, k3)) != Status::kOk)
    return diverged(y, t + 0.75 * h, st);
  x_.zf += h * ((2.0 / 9.0) * k1.zf + (1.0 / 3.0) * k2.dx.zf + (4.0 / 9.0) * k3.dx.zf);
  x_.zf_dot += h * ((2.0 / 9.0) * k1.zf_dot + (1.0 / 3.0) * k2.dx.zf_dot + (4.0 / 9.0) * k3.dx.zf_dot);
  return finish_piece(b);
}

// One Adams–Bashforth step of order 4 from (t_, x_) to b = t_ + h: the derivatives at the last four
// grid points (now_ and the history), no new stage; the evaluation at the new state becomes now_.
Status SetpointGenerator::adams_piece(double b) {
  const double h = b - t_;
  const State& f0 = now_.dx;
  const State& f1 = history_[0];
  const State& f2 = history_[1];
  const State& f3 = history_[2];
  const double c0 = h * (55.0 / 24.0), c1 = h * (-59.0 / 24.0), c2 = h * (37.0 / 24.0), c3 = h * (-9.0 / 24.0);
  x_.zf += c0 * f0.zf + c1 * f1.zf + c2 * f2.zf + c3 * f3.zf;
  x_.zf_dot += c0 * f0.zf_dot + c1 * f1.zf_dot + c2 * f2.zf_dot + c3 * f3.zf_dot;
  return finish_piece(b);
}

// After either step: the new time, the runaway check, the phase changes, the output at the new state.
Status SetpointGenerator::finish_piece(double b) {
  Status st = Status::kOk;
  t_ = b;
  if (runaway(x_) >= 0) return diverged(x_, t_, Status::kDiverged);
  // At the end of the law the winches ramp to rest, then hold.
  if (phase_ == Phase::kMoving && t_ >= plan_.motion.duration() - 1e-12 && (st = arrive()) != Status::kOk) return st;
  if (phase_ == Phase::kArriving && t_ >= arrival_t0_ + arrival_duration_ - 1e-12) phase_ = Phase::kHolding;
  return output_at_now();
}

// A free coordinate has run away when it is not finite or has left the band of its start and goal
// values widened by a metre or a radian (no move swings a platform that far: the integration of
// unstable zero dynamics does, within tens of milliseconds).
int SetpointGenerator::runaway(const State& x) const {
  constexpr double kBand = 1.0;  // m or rad
  for (int j = 0; j < x.zf.size(); ++j) {
    const int c = plan_.controlled.free_at(j);
    const double lo = std::fmin(start_c_[c], goal_c_[c]) - kBand, hi = std::fmax(start_c_[c], goal_c_[c]) + kBand;
    if (!std::isfinite(x.zf[j]) || !std::isfinite(x.zf_dot[j]) || !(x.zf[j] >= lo && x.zf[j] <= hi)) return j;
  }
  return -1;
}

// A failure at a state that has run away is the divergence (kDiverged, naming the coordinate and
// the time), not the NaN or the singular Jacobian it ends in.
Status SetpointGenerator::diverged(const State& x, double t, Status otherwise) {
  const int j = runaway(x);
  if (j < 0) return otherwise;
  diverged_coordinate_ = plan_.controlled.free_at(j);
  diverged_time_ = t;
  return Status::kDiverged;
}

// One step of the grid, cut at the law's corners inside it (at most kMaxPiecesPerStep pieces;
// corners closer than 1 ns to the end are not worth a cut). A whole step on a smooth stretch of the
// law whose last three grid derivatives are on the same stretch is an Adams–Bashforth step; any
// other piece (the first three after a start, a corner, a phase change) is a Bogacki–Shampine one.
Status SetpointGenerator::integrate_step() {
  const double end = t_ + h_;
  for (int k = 1; k <= kMaxPiecesPerStep; ++k) {
    double b = end;
    const double corner = next_corner(t_);
    if (k < kMaxPiecesPerStep && corner < end - 1e-9) b = corner;
    // The derivative at the piece's start joins the history only if the piece is a whole step
    // and the law stays smooth through its end (a corner at the end starts a new stretch).
    const bool whole = k == 1 && b == end;
    const bool smooth = whole && corner > end + 1e-9;
    const Phase before = phase_;
    const State f0 = now_.dx;
    const Status st = whole && history_count_ >= 3 ? adams_piece(b) : piece(b);
    if (st != Status::kOk) return st;
    if (smooth && phase_ == before) {
      history_[2] = history_[1];
      history_[1] = history_[0];
      history_[0] = f0;
      if (history_count_ < 3) ++history_count_;
    } else {
      history_count_ = 0;
    }
    if (b == end) return st;
  }
  return Status::kOk;
}

void SetpointGenerator::fill(Setpoint& out) const {
  out.t = t_;
  out.phase = phase_;
  // now_'s kinematics (R, H at now_.zeta) carry the pose of P: no second trigonometry.
  out.pose = pose_from_point(now_.R, now_.zeta, plan_.controlled_point);
  out.pose_rate = pose_rate_from_point(now_.R, now_.H, now_.zeta_dot, plan_.controlled_point);
  out.lengths = now_.lengths;
  out.length_rates = now_.length_rates;
  out.tensions = now_.tensions;
}

Status SetpointGenerator::validate(const Robot& robot, const Plan& plan) const {
  if (plan.controlled.n != robot.n) return Status::kInvalidArgument;
  if (!plan.start.allFinite() || !plan.goal.allFinite() || !plan.controlled_point.allFinite())
    return Status::kNotFinite;
  if (!(plan.control_period > 0.0) || plan.substeps < 1 || !(plan.hold_time >= 0.0) ||
      !std::isfinite(plan.min_tension) || !(plan.arrival_deceleration >= 0.0) ||
      !std::isfinite(plan.arrival_deceleration))
    return Status::kInvalidArgument;
  if (validate_shaper(plan.motion.shaper, true) != Status::kOk) return Status::kInvalidArgument;
  if (validate_elasticity(plan.elasticity) != Status::kOk) return Status::kInvalidArgument;
  if (!std::isfinite(plan.motion.jerk_time) || plan.motion.jerk_time < 0.0) return Status::kInvalidArgument;
  TrapezoidalLaw check;
  if (make_trapezoid(plan.motion.law.T, plan.motion.law.alpha, check) != Status::kOk) return Status::kInvalidArgument;
  return Status::kOk;
}

// At t = 0, at rest at the plan's start, with the evaluation there.
void SetpointGenerator::reset() {
  const int lambda = 6 - robot_.n;
  t_ = 0.0;
  last_request_ = 0.0;
  phase_ = Phase::kMoving;
  last_pose_ = start_c_;
  last_pose_rate_.setZero();
  last_pose_accel_.setZero();
  last_J_perp_.resize(6, 0);
  last_pose_t_ = 0.0;
  diverged_coordinate_ = -1;
  diverged_time_ = 0.0;
  history_count_ = 0;
  x_.zf.resize(lambda);
  x_.zf_dot = VecF<double>::Zero(lambda);
  for (int j = 0; j < lambda; ++j) x_.zf[j] = start_c_[plan_.controlled.free_at(j)];
}

Status SetpointGenerator::arm(const Robot& robot, const Plan& plan) {
  phase_ = Phase::kIdle;
  const Status st0 = validate(robot, plan);
  if (st0 != Status::kOk) return st0;
  robot_ = with_origin(robot, plan.controlled_point);
  plan_ = plan;
  start_c_ = pose_of_point(robot.angles, plan.start, plan.controlled_point);
  goal_c_ = pose_of_point(robot.angles, plan.goal, plan.controlled_point);
  plan_.motion.stop_at = kNoStop;
  h_ = plan.control_period / plan.substeps;
  corners_.init(plan_.motion);
  law_piece_.reset();
  reset();
  const Status st = output_at_now();
  if (st != Status::kOk) phase_ = Phase::kIdle;
  return st;
}

Status SetpointGenerator::stop() {
  if (phase_ != Phase::kMoving) return Status::kWrongState;
  if (stopping()) return Status::kOk;
  plan_.motion.stop_at = t_;
  corners_.init(plan_.motion);
  law_piece_.reset();
  history_count_ = 0;  // the derivatives before t_ belong to the law without the stop
  // The law's acceleration changes at t_: the cached first stage must be the new one.
  const Status st = output_at_now();
  if (st != Status::kOk) phase_ = Phase::kIdle;
  return st;
}

Status SetpointGenerator::process(double t, Setpoint& out) {
  if (phase_ == Phase::kIdle) return Status::kWrongState;
  // A clock fault is a fault: stop rather than guess.
  if (!std::isfinite(t)) {
    phase_ = Phase::kIdle;
    return Status::kNotFinite;
  }
  if (t < last_request_ - 1e-12) {  // time does not run backwards
    phase_ = Phase::kIdle;
    return Status::kTimeJump;
  }
  last_request_ = t;
  int steps = 0;
  while (t_ + 0.5 * h_ <= t) {
    if (++steps > kMaxStepsPerPeriod) {
      phase_ = Phase::kIdle;
      return Status::kTimeJump;  // a jump the cycle cannot cover
    }
    const Status st = integrate_step();
    if (st != Status::kOk) {
      phase_ = Phase::kIdle;
      return st;
    }
  }
  fill(out);
  return Status::kOk;
}

}  // namespace cdpr
