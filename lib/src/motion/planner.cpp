#include "cdpr/motion/planner.hpp"

#include <cmath>

namespace cdpr {
namespace {
constexpr double kMaxStepPhase = 0.05;  // h·ω_max of the generator's integration steps
double sinc(double x) { return std::fabs(x) < 1e-12 ? 1.0 : std::sin(x) / x; }
}  // namespace

double trapezoid_residual_ratio(const ShapedLaw& law, double f_hz) {
  const double T = law.law.T, a = law.law.alpha;
  // A jerk limit is a moving average of jerk_time: one more factor |sinc(π f jerk_time)|.
  const double jerk = law.jerk_time > 0.0 ? std::fabs(sinc(kPi * f_hz * law.jerk_time)) : 1.0;
  return std::fabs(sinc(kPi * f_hz * a * T) * sinc(kPi * f_hz * (1.0 - a) * T)) * jerk *
         residual_vibration(law.shaper, f_hz, 0.0);
}

Status analyse_move(const Robot& robot, const MoveRequest& r, MoveAnalysis& analysis, PlanReport& report) {
  report = PlanReport{};
  if (r.controlled.n != robot.n) return Status::kInvalidArgument;
  if (!r.from.allFinite() || !r.to.allFinite()) return Status::kNotFinite;
  if (r.path_samples < 2 || r.path_samples > kMaxPathSamples) return Status::kInvalidArgument;

  // Both ends must be stable equilibria with all cables taut.
  EquilibriumAnalysis start, goal;
  Status st = analyse_at_controlled(robot, r.controlled, r.from, AnalysisOptions{}, start);
  if (st != Status::kOk) {
    report.failed_end = 0;
    return st;
  }
  Vec6<double> to_guess = r.to;
  for (int j = 0; j < r.controlled.free_count(); ++j) to_guess[r.controlled.free_at(j)] = start.pose[r.controlled.free_at(j)];
  st = analyse_at_controlled(robot, r.controlled, r.to, AnalysisOptions{}, goal);
  if (st != Status::kOk) st = analyse_at_controlled(robot, r.controlled, to_guess, AnalysisOptions{}, goal);
  if (st != Status::kOk) {
    report.failed_end = 1;
    return st;
  }

  // Frequencies along the path → the band the shaper must cover.
  PathSample samples[kMaxPathSamples];
  PathFrequencies path;
  st = analyse_path(robot, r.controlled, start.pose, goal.pose, r.frequency_angle_law, r.path_samples, samples, path);
  if (st != Status::kOk) {
    report.failed_end = 2;
    return st;
  }
  analysis.controlled = r.controlled;
  analysis.start = start.pose;
  analysis.goal = goal.pose;
  analysis.f_min = report.f_min = path.f_min;
  analysis.f_max = report.f_max = path.f_max;
  return Status::kOk;
}

Status plan_law(const MoveRequest& r, const MoveAnalysis& a, Plan& plan, PlanReport& report) {
  report.f_min = a.f_min;
  report.f_max = a.f_max;
  report.predicted_residual = 0.0;
  if (!std::isfinite(r.T) || !std::isfinite(r.alpha) || !std::isfinite(r.jerk_time)) return Status::kNotFinite;
  if (r.jerk_time < 0.0) return Status::kInvalidArgument;
  const int n = a.controlled.n;
  // The law: given, or the shortest within the limits.
  TrapezoidalLaw law;
  Status st;
  if (r.use_limits) {
    double d[kMaxCables];
    for (int k = 0; k < n; ++k) d[k] = a.goal[a.controlled.dependent_at(k)] - a.start[a.controlled.dependent_at(k)];
    st = time_optimal_trapezoid(d, r.v_max, r.a_max, n, law);
  } else {
    st = make_trapezoid(r.T, r.alpha, law);
  }
  if (st != Status::kOk) return st;

  InputShaper shaper = unit_shaper();
  if (r.kind != LawKind::kStandard) {
    st = design_band_shaper(r.shaper, a.f_min, a.f_max, r.zeta, r.v_tol, shaper);
    if (st != Status::kOk) return st;
  }
  Plan p;
  p.start = a.start;
  p.goal = a.goal;
  p.controlled = a.controlled;
  p.motion.law = law;
  p.motion.shaper = shaper;
  p.motion.jerk_time = r.jerk_time;
  if (r.kind == LawKind::kStandardLong) {
    // STD_{T+ΔT}: the unshaped law stretched by the designed shaper's duration, same α.
    p.motion.law.T = law.T + shaper.duration();
    p.motion.shaper = unit_shaper();
  }
  p.control_period = r.control_period;
  // Integration steps short against the fastest mode (h·ω_max ≤ 0.05): one per period at 1 kHz
  // for the prototype (h·ω ≈ 0.014).
  const double h_omega = 2.0 * kPi * a.f_max * r.control_period;
  p.substeps = h_omega > kMaxStepPhase ? static_cast<int>(std::ceil(h_omega / kMaxStepPhase)) : 1;
  p.hold_time = r.hold_time;
  p.min_tension = r.min_tension;
  p.elasticity = r.elasticity;
  double worst = 0.0;
  for (int j = 0; j <= 64; ++j)
    worst = std::fmax(worst, trapezoid_residual_ratio(p.motion, a.f_min + (a.f_max - a.f_min) * j / 64.0));
  report.predicted_residual = worst;
  plan = p;
  return Status::kOk;
}

Status plan_move(const Robot& robot, const MoveRequest& r, Plan& plan, PlanReport& report) {
  MoveAnalysis analysis;
  const Status st = analyse_move(robot, r, analysis, report);
  if (st != Status::kOk) return st;
  return plan_law(r, analysis, plan, report);
}

}  // namespace cdpr
