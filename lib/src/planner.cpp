#include "cdpr/motion/planner.hpp"

#include <cmath>

namespace cdpr {
namespace {
constexpr double kMaxStepPhase = 0.05;  // h·ω_max of the generator's integration steps
double sinc(double x) { return std::fabs(x) < 1e-12 ? 1.0 : std::sin(x) / x; }
}  // namespace

double trapezoid_residual_ratio(const ShapedLaw& law, double f_hz) {
  const double T = law.law.T, a = law.law.alpha;
  return std::fabs(sinc(kPi * f_hz * a * T) * sinc(kPi * f_hz * (1.0 - a) * T)) *
         residual_vibration(law.shaper, f_hz, 0.0);
}

Status plan_move(const Robot& robot, const MoveRequest& r, Plan& plan, PlanReport& report) {
  report = PlanReport{};
  if (r.controlled.n != robot.n) return Status::kInvalidArgument;
  if (!r.from.allFinite() || !r.to.allFinite() || !std::isfinite(r.T) || !std::isfinite(r.alpha))
    return Status::kNotFinite;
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
  report.f_min = path.f_min;
  report.f_max = path.f_max;

  // The law: given, or the shortest within the limits.
  TrapezoidalLaw law;
  if (r.use_limits) {
    double d[kMaxCables];
    for (int k = 0; k < robot.n; ++k) d[k] = goal.pose[r.controlled.dependent_at(k)] - start.pose[r.controlled.dependent_at(k)];
    st = time_optimal_trapezoid(d, r.v_max, r.a_max, robot.n, law);
  } else {
    st = make_trapezoid(r.T, r.alpha, law);
  }
  if (st != Status::kOk) return st;

  InputShaper shaper = unit_shaper();
  if (r.kind != LawKind::kStandard) {
    const double fc = 0.5 * (path.f_min + path.f_max);
    switch (r.shaper) {
      case ShaperChoice::kMulti: st = multi_mode_shaper(path.f_min, path.f_max, shaper); break;
      case ShaperChoice::kBand: st = band_shaper(path.f_min, path.f_max, r.zeta, r.v_tol, shaper); break;
      case ShaperChoice::kZv: st = design_shaper(ShaperType::kZv, fc, r.zeta, r.v_tol, shaper); break;
      case ShaperChoice::kZvd: st = design_shaper(ShaperType::kZvd, fc, r.zeta, r.v_tol, shaper); break;
      case ShaperChoice::kZvdd: st = design_shaper(ShaperType::kZvdd, fc, r.zeta, r.v_tol, shaper); break;
      case ShaperChoice::kMzv: st = design_shaper(ShaperType::kMzv, fc, r.zeta, r.v_tol, shaper); break;
      case ShaperChoice::kEi: st = design_shaper(ShaperType::kEi, fc, r.zeta, r.v_tol, shaper); break;
      case ShaperChoice::kEi2: st = design_shaper(ShaperType::kEi2, fc, r.zeta, r.v_tol, shaper); break;
      case ShaperChoice::kEi3: st = design_shaper(ShaperType::kEi3, fc, r.zeta, r.v_tol, shaper); break;
    }
    if (st != Status::kOk) return st;
  }
  Plan p;
  p.start = start.pose;
  p.goal = goal.pose;
  p.controlled = r.controlled;
  p.motion.law = law;
  p.motion.shaper = shaper;
  if (r.kind == LawKind::kStandardLong) {
    // STD_{T+ΔT}: the unshaped law stretched by the designed shaper's duration, same α.
    p.motion.law.T = law.T + shaper.duration();
    p.motion.shaper = unit_shaper();
  }
  p.control_period = r.control_period;
  // Integration steps short against the fastest mode (h·ω_max ≤ 0.05): one per period at 1 kHz
  // for the prototype (h·ω ≈ 0.014).
  const double h_omega = 2.0 * kPi * path.f_max * r.control_period;
  p.substeps = h_omega > kMaxStepPhase ? static_cast<int>(std::ceil(h_omega / kMaxStepPhase)) : 1;
  p.hold_time = r.hold_time;
  p.min_tension = r.min_tension;
  double worst = 0.0;
  for (int j = 0; j <= 64; ++j)
    worst = std::fmax(worst, trapezoid_residual_ratio(p.motion, path.f_min + (path.f_max - path.f_min) * j / 64.0));
  report.predicted_residual = worst;
  plan = p;
  return Status::kOk;
}

}  // namespace cdpr
