// The dry run (SetpointGenerator::check_and_arm): the whole plan streamed once through process() on
// the control-period grid, the move and a hold window, as the cycle will stream it. It predicts the
// tensions (rigid, and through the cables' axial dynamics when they are elastic: ElasticTensionFilter)
// and the residual of the free coordinates after arrival, hands every setpoint to an observer (the
// controller's limit checks), and arms the plan only when no cable falls below the minimum.
#include <cmath>
#include <limits>

#include "cdpr/dynamics/cable_elasticity.hpp"
#include "cdpr/motion/setpoint_generator.hpp"

namespace cdpr {

void elastic_sample(const Robot& robot, const CableElasticity& e, const Mat3<double>& R, const MatN6<double>& Xi,
                    const VecN<double>& tensions, const Setpoint& s, ElasticSample& out) {
  out.R = R;
  out.Xi = Xi;
  out.tensions = tensions;
  out.lengths = s.lengths;
  out.rates = s.length_rates;
  out.commanded.resize(robot.n);
  for (int i = 0; i < robot.n; ++i)
    out.commanded[i] = e.csp_drives ? robot.cables[i].winch.quantized(s.lengths[i]) : s.lengths[i];
}

namespace {

void track_min(const VecN<double>& tensions, double t, VecN<double>& low, double* at) {
  for (int i = 0; i < tensions.size(); ++i) {
    if (tensions[i] < low[i]) {
      low[i] = tensions[i];
      at[i] = t;
    }
  }
}

void note_axial(const AxialModes& m, TensionPrediction& p) {
  constexpr double kToHz = 1.0 / (2.0 * kPi);
  if (m.n < 1) return;
  p.axial_hz_min = p.axial_hz_min > 0.0 ? std::fmin(p.axial_hz_min, m.omega[0] * kToHz) : m.omega[0] * kToHz;
  p.axial_hz_max = std::fmax(p.axial_hz_max, m.omega[m.n - 1] * kToHz);
}
}  // namespace

Status SetpointGenerator::check_and_arm(const Robot& robot, const Plan& plan, TensionPrediction* prediction,
                                        SetpointObserver* observer) {
  const int lambda = 6 - robot.n;
  TensionPrediction p;
  p.min_tension = VecN<double>::Constant(robot.n, 1e300);
  p.rigid_min_tension = p.min_tension;
  p.residual_amplitude = VecF<double>::Zero(lambda);
  for (int i = 0; i < robot.n; ++i) p.min_tension_time[i] = p.rigid_min_tension_time[i] = 0.0;
  const bool elastic = !plan.elasticity.rigid();
  p.elastic = elastic;
  p.required = plan.min_tension + (elastic ? plan.elasticity.margin : 0.0);
  ElasticTensionFilter filter;
  ElasticSample sample;
  VecN<double> elastic_tensions;

  // Dry run: the stream itself, the move and the hold window, tensions at every control period.
  dry_run_ = true;
  Status st = arm(robot, plan);
  if (st == Status::kOk) {
    // At rest before the move (the law's acceleration sampled before it starts): the tensions the
    // platform hangs on until the winches move, and the left limit of the first jump.
    Evaluation rest;
    st = evaluate(0.0, -1.0, Phase::kMoving, x_, true, rest);
    for (int i = 0; i < robot.n && st == Status::kOk; ++i) p.min_tension[i] = p.rigid_min_tension[i] = rest.tensions[i];
    if (st == Status::kOk && elastic) {
      // The cables start at rest on those tensions; the first period carries them to the law's.
      Setpoint at_rest;
      at_rest.lengths = rest.lengths;
      at_rest.length_rates = VecN<double>::Zero(robot.n);
      elastic_sample(robot, plan.elasticity, rest.R, rest.Xi, rest.tensions, at_rest, sample);
      st = filter.reset(robot_, plan.elasticity, sample);  // Ξ and M about the controlled point
      if (st == Status::kOk) note_axial(filter.modes(), p);
    }
  }
  const double end = plan.motion.duration() + plan.hold_time;
  // The period count converted only when it fits the step counter (a duration of 1e17 s or NaN
  // would overflow the conversion, undefined behaviour, and could run no step at all).
  const double count = std::ceil(end / plan.control_period - 1e-9);
  if (st == Status::kOk && !(count >= 0.0 && count < static_cast<double>(std::numeric_limits<int>::max())))
    st = Status::kOutOfRange;
  const long periods = st == Status::kOk ? static_cast<long>(count) : -1;
  for (long k = 0; k <= periods && st == Status::kOk; ++k) {
    Setpoint s;
    st = process(static_cast<double>(k) * plan.control_period, s);
    if (st != Status::kOk) break;
    track_min(s.tensions, s.t, p.rigid_min_tension, p.rigid_min_tension_time);
    if (!elastic) {
      track_min(s.tensions, s.t, p.min_tension, p.min_tension_time);
    } else if (k > 0) {
      elastic_sample(robot, plan.elasticity, now_.R, now_.Xi, s.tensions, s, sample);
      st = filter.process(plan.control_period, sample, elastic_tensions);
      if (st != Status::kOk) break;
      track_min(elastic_tensions, s.t, p.min_tension, p.min_tension_time);
      note_axial(filter.modes(), p);
      s.elastic_tensions = elastic_tensions;
    } else {
      s.elastic_tensions = sample.tensions;  // at rest: the first period has not yet moved the cables
    }
    if (s.phase != Phase::kMoving) {
      for (int j = 0; j < lambda; ++j) {
        const int c = plan_.controlled.free_at(j);
        p.residual_amplitude[j] = std::fmax(p.residual_amplitude[j], std::fabs(s.pose[c] - plan_.goal[c]));
      }
    }
    p.steps = static_cast<int>(k);
    if (k == 0) p.start_lengths = s.lengths;
    if (observer) st = observer->observe(s);
  }
  dry_run_ = false;
  if (st == Status::kDiverged) {
    p.diverged_coordinate = diverged_coordinate_;
    p.diverged_time = diverged_time_;
  }
  // Where the winches come to rest (the next move starts there), whether or not the hold window
  // reached it.
  if (phase_ == Phase::kArriving || phase_ == Phase::kHolding) {
    VecN<double> rates, accel;
    arrival_at(arrival_t0_ + arrival_duration_, arrival_t0_ + arrival_duration_, p.held_lengths, rates, accel);
  }
  for (int i = 0; i < robot.n; ++i) {
    if (p.worst_cable < 0 || p.min_tension[i] < p.min_tension[p.worst_cable]) p.worst_cable = i;
  }
  p.worst_time = p.worst_cable >= 0 ? p.min_tension_time[p.worst_cable] : 0.0;
  if (prediction) *prediction = p;
  phase_ = Phase::kIdle;
  if (st != Status::kOk) return st;
  if (p.min_tension[p.worst_cable] < p.required) return Status::kSlackCable;
  return arm(robot, plan);
}

}  // namespace cdpr
