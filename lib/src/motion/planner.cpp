#include "cdpr/motion/planner.hpp"

#include <cmath>

#include "cdpr/kinematics/platform_origin.hpp"

namespace cdpr {
namespace {
constexpr double kMaxStepPhase = 0.05;  // h·ω_max of the generator's integration steps
double sinc(double x) {
  return std::fabs(x) < 1e-12 ? 1.0 : std::sin(x) / x;
}

// The zero dynamics at every sample of an analysed path: the worst (fastest growth when unstable,
// else the stiffest) and the stiffest rate over the path.
Status zero_dynamics_along(const Robot& robot, const CoordinateSplit& controlled, const PathSample* samples, int count,
                           ZeroDynamicsAlongPath& out) {
  out = ZeroDynamicsAlongPath{};
  out.stable = true;
  for (int k = 0; k < count; ++k) {
    ZeroDynamics z;
    const Status st = zero_dynamics_at_rest(robot, controlled, samples[k].pose, z);
    if (st == Status::kSingular) {  // M_f singular: the prescribed motion does not fix the free one
      z = ZeroDynamics{};
      z.lambda = robot.free_count();
      z.growth_rate = 1e300;
    } else if (st != Status::kOk) {
      return st;
    }
    const bool worse =
        out.stable ? (!z.stable || z.fastest > out.worst.fastest) : z.growth_rate > out.worst.growth_rate;
    if (k == 0 || worse) {
      out.worst = z;
      out.worst_s = samples[k].s;
    }
    out.stable = out.stable && z.stable && z.growth_rate < 1e300;
    out.fastest = std::fmax(out.fastest, z.fastest);
    for (int i = 0; i < z.lambda; ++i) {
      const double rate = std::sqrt(std::sqrt(z.real[i] * z.real[i] + z.imaginary[i] * z.imaginary[i]));
      out.slowest = k == 0 && i == 0 ? rate : std::fmin(out.slowest, rate);
    }
  }
  out.checked = true;
  return Status::kOk;
}

// Frequencies and zero dynamics along the straight path of `robot`'s controlled coordinates between
// two equilibria.
Status analyse_path_of(const Robot& robot, const MoveRequest& r, const Vec6<double>& start, const Vec6<double>& goal,
                       PathFrequencies& path, ZeroDynamicsAlongPath& zero) {
  PathSample samples[kMaxPathSamples];
  const Status st =
      analyse_path(robot, r.controlled, start, goal, r.frequency_angle_law, r.path_samples, samples, path);
  if (st != Status::kOk) return st;
  return zero_dynamics_along(robot, r.controlled, samples, r.path_samples, zero);
}

// The controlled points tried when P's zero dynamics are unstable: G, then points on the platform's
// z axis through G, nearest first (P→C, platform frame).
constexpr int kPointCandidates = 9;
Vec3<double> point_candidate(const Robot& robot, int k) {
  static constexpr double kOffsets[kPointCandidates] = {0.0, -0.05, 0.05, -0.1, 0.1, -0.2, 0.2, -0.4, 0.4};
  return robot.com + Vec3<double>(0.0, 0.0, kOffsets[k]);
}

// The path with C prescribed for each candidate C until one has stable zero dynamics.
Status choose_point(const Robot& robot, const MoveRequest& r, const Vec6<double>& start, const Vec6<double>& goal,
                    MoveAnalysis& a) {
  Status last = Status::kUnstableZeroDynamics;
  for (int k = 0; k < kPointCandidates; ++k) {
    const Vec3<double> c = point_candidate(robot, k);
    if (c.norm() < 1e-9) continue;  // P itself
    const Robot moved = with_origin(robot, c);
    PathFrequencies path;
    ZeroDynamicsAlongPath zero;
    const Status st = analyse_path_of(moved, r, pose_of_point(robot.angles, start, c),
                                      pose_of_point(robot.angles, goal, c), path, zero);
    if (st != Status::kOk) {
      last = st;
      continue;
    }
    if (k == 0 || zero.stable) a.zero_dynamics = zero;  // G's, unless another point is stable
    if (!zero.stable) continue;
    a.point = k == 0 ? ControlledPoint::kCentreOfMass : ControlledPoint::kOther;
    a.controlled_point = c;
    a.f_min = path.f_min;
    a.f_max = path.f_max;
    return Status::kOk;
  }
  return last == Status::kOk ? Status::kUnstableZeroDynamics : last;
}

void copy_point(const MoveAnalysis& a, PlanReport& report) {
  report.point = a.point;
  report.controlled_point = a.controlled_point;
  report.origin_zero_dynamics = a.origin_zero_dynamics;
  report.zero_dynamics = a.zero_dynamics;
}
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
  for (int j = 0; j < r.controlled.free_count(); ++j)
    to_guess[r.controlled.free_at(j)] = start.pose[r.controlled.free_at(j)];
  st = analyse_at_controlled(robot, r.controlled, r.to, AnalysisOptions{}, goal);
  if (st != Status::kOk) st = analyse_at_controlled(robot, r.controlled, to_guess, AnalysisOptions{}, goal);
  if (st != Status::kOk) {
    report.failed_end = 1;
    return st;
  }

  // Frequencies along the path → the band the shaper must cover; the zero dynamics along it →
  // whether prescribing P's motion can be integrated at all.
  PathFrequencies path;
  MoveAnalysis a;
  st = analyse_path_of(robot, r, start.pose, goal.pose, path, a.origin_zero_dynamics);
  if (st != Status::kOk) {
    report.failed_end = 2;
    return st;
  }
  a.controlled = r.controlled;
  a.start = start.pose;
  a.goal = goal.pose;
  a.f_min = path.f_min;
  a.f_max = path.f_max;
  a.zero_dynamics = a.origin_zero_dynamics;
  if (!a.origin_zero_dynamics.stable) {
    // Another controlled point for the same poses, or a refusal that says why.
    st = r.point_choice == PointChoice::kStable ? choose_point(robot, r, start.pose, goal.pose, a)
                                                : Status::kUnstableZeroDynamics;
  }
  report.f_min = a.f_min;
  report.f_max = a.f_max;
  copy_point(a, report);
  if (st != Status::kOk) {
    report.failed_end = 2;
    return st;
  }
  analysis = a;
  return Status::kOk;
}

Status plan_law(const MoveRequest& r, const MoveAnalysis& a, Plan& plan, PlanReport& report) {
  report.f_min = a.f_min;
  report.f_max = a.f_max;
  copy_point(a, report);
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

  // The shaper's band: the free-motion frequencies, and, when the planner chose another controlled
  // point than P, those of that point's internal dynamics too (a camera rig with G prescribed rings
  // at 2.2-2.8 Hz during the move, above its 1.2-2.0 Hz free motion; shaping only the latter left
  // 0.22 rad instead of 0.03). With P prescribed the band stays the paper's (on its robot P's internal
  // dynamics, 1.25-1.92 Hz, lie inside the free-motion band 1.19-2.21 anyway).
  double lo = a.f_min, hi = a.f_max;
  if (a.point != ControlledPoint::kOrigin && a.zero_dynamics.checked && a.zero_dynamics.stable) {
    lo = std::fmin(lo, a.zero_dynamics.slowest / (2.0 * kPi));
    hi = std::fmax(hi, a.zero_dynamics.fastest / (2.0 * kPi));
  }
  report.design_f_min = lo;
  report.design_f_max = hi;
  InputShaper shaper = unit_shaper();
  if (r.kind != LawKind::kStandard) {
    st = design_band_shaper(r.shaper, lo, hi, r.zeta, r.v_tol, shaper);
    if (st != Status::kOk) return st;
  }
  Plan p;
  p.start = a.start;
  p.goal = a.goal;
  p.controlled = a.controlled;
  p.controlled_point = a.controlled_point;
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
  // for the prototype (h·ω ≈ 0.014). The integrated dynamics are the zero dynamics of the controlled
  // point, whose rates (|a|^½) are not the free-motion frequencies: the faster of the two.
  const double h_omega = std::fmax(2.0 * kPi * a.f_max, a.zero_dynamics.fastest) * r.control_period;
  p.substeps = h_omega > kMaxStepPhase ? static_cast<int>(std::ceil(h_omega / kMaxStepPhase)) : 1;
  p.hold_time = r.hold_time;
  p.min_tension = r.min_tension;
  p.elasticity = r.elasticity;
  double worst = 0.0;
  for (int j = 0; j <= 64; ++j) worst = std::fmax(worst, trapezoid_residual_ratio(p.motion, lo + (hi - lo) * j / 64.0));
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
