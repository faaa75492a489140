// Planning a move from the model: equilibria at both ends, natural frequencies along the path,
// the shaper designed from [f_min, f_max], the motion law (given, or timed from limits), and the
// predicted residual bound. Section VI's three laws: STD_T, STD_T-IS and STD_{T+ΔT}.
#pragma once

#include "cdpr/dynamics/internal_dynamics_stability.hpp"
#include "cdpr/motion/path_frequencies.hpp"
#include "cdpr/motion/setpoint_generator.hpp"

namespace cdpr {

inline constexpr int kMaxPathSamples = 65;

enum class LawKind { kStandard, kShaped, kStandardLong };
// The one list of laws and their names, for every tool (as kShaperKinds and shaper_kind_name are).
inline constexpr LawKind kLawKinds[] = {LawKind::kStandard, LawKind::kShaped, LawKind::kStandardLong};
const char* law_kind_name(LawKind kind);   // "std", "is", "std-long": the options' spelling
const char* law_kind_title(LawKind kind);  // "STD_T", "STD_T-IS", "STD_{T+dT}": the paper's
// The kind named `name` (as law_kind_name spells it); false when there is none.
bool parse_law_kind(const char* name, LawKind& kind);

// Which point's motion a plan prescribes (dynamics/internal_dynamics_stability.hpp): the platform
// frame's origin P as the robot file puts it, refusing the move (kUnstableZeroDynamics) when the
// free coordinates' dynamics are unstable with P prescribed; or P when they are stable, else the
// centre of mass G, else the point nearest G (on the platform's z axis through G) for which they
// are. The start and goal poses are the same either way, and every pose a plan reports is P's.
enum class PointChoice { kAsGiven, kStable };
enum class ControlledPoint { kOrigin, kCentreOfMass, kOther };

// The linearised zero dynamics over the path's samples (each at its equilibrium).
struct ZeroDynamicsAlongPath {
  bool checked = false;
  bool stable = false;
  double worst_s = 0.0;  // path parameter of the worst sample (the fastest growth, or the stiffest)
  ZeroDynamics worst;
  double fastest = 0.0;  // rad/s: max |a|^½ over the path (the integration must resolve it)
  double slowest = 0.0;  // rad/s: min |a|^½ over the path
};

struct MoveRequest {
  Vec6<double> from = Vec6<double>::Zero();  // controlled coordinates of the start (others: a guess)
  Vec6<double> to = Vec6<double>::Zero();    // controlled coordinates of the goal
  CoordinateSplit controlled;
  LawKind kind = LawKind::kShaped;
  double T = 1.5, alpha = 0.2;  // the law, unless limits are given
  double jerk_time = 0.0;       // s: a jerk-limited base law (ShapedLaw::jerk_time), 0: none
  bool use_limits = false;
  double v_max[kMaxCables] = {};  // per controlled coordinate (m/s or rad/s)
  double a_max[kMaxCables] = {};
  ShaperKind shaper = ShaperKind::kMulti;
  double zeta = 0.0, v_tol = 0.05;                   // damping ratio, tolerance (band and EI shapers)
  int path_samples = 33;                             // ≤ kMaxPathSamples
  AngleLaw frequency_angle_law = AngleLaw::kLinear;  // how controlled angles move while sampling f
  double control_period = 1e-3, hold_time = 2.0, min_tension = 1.0;
  CableElasticity elasticity;  // what the tension prediction assumes (default rigid)
  PointChoice point_choice = PointChoice::kStable;
};

struct PlanReport {
  double f_min = 0.0, f_max = 0.0;  // along the path
  double predicted_residual = 0.0;  // max over [f_min, f_max] of |sinc(πfαT) sinc(πf(1−α)T)| V(f)
  // The band the shaper is designed for: the free-motion frequencies along the path and those of the
  // internal dynamics of the controlled point (|a|^½/2π; while the law runs the free coordinates ring
  // at these, and their state at arrival is what the free motion then swings with).
  double design_f_min = 0.0, design_f_max = 0.0;
  int failed_end = -1;  // 0 start, 1 goal, 2 a path sample, when the plan fails there
  // The controlled point: P unless prescribing P's motion has unstable zero dynamics on this path.
  ControlledPoint point = ControlledPoint::kOrigin;
  Vec3<double> controlled_point = Vec3<double>::Zero();  // P→C, platform frame
  ZeroDynamicsAlongPath origin_zero_dynamics;            // with P prescribed
  ZeroDynamicsAlongPath zero_dynamics;                   // with C prescribed (= the above when C = P)
};

// What a move's laws share, and the expensive part of planning (both equilibria, the frequencies
// along the path): computed once by analyse_move, then any number of laws are made from it.
struct MoveAnalysis {
  CoordinateSplit controlled;
  Vec6<double> start = Vec6<double>::Zero();  // static equilibria at both ends
  Vec6<double> goal = Vec6<double>::Zero();
  double f_min = 0.0, f_max = 0.0;  // natural frequencies along the path
  ControlledPoint point = ControlledPoint::kOrigin;
  Vec3<double> controlled_point = Vec3<double>::Zero();  // P→C, platform frame (Plan::controlled_point)
  ZeroDynamicsAlongPath origin_zero_dynamics, zero_dynamics;
};

// Whether a goal's controlled coordinates are the start's, to 0.1 mm or 0.1 mrad (a few encoder
// counts: a start found from the winches' lengths is only that close to a pose given by hand): no move.
inline bool null_move(const Vec6<double>& from, const Vec6<double>& to, const CoordinateSplit& controlled) {
  for (int k = 0; k < controlled.n; ++k) {
    const int i = controlled.dependent_at(k);
    const double d = to[i] - from[i];
    if (d > 1e-4 || d < -1e-4) return false;
  }
  return true;
}

// The residual amplitude of one undamped mode after a (shaped) trapezoid, relative to a step:
// |sinc(π f α T) · sinc(π f (1 − α) T)| × V(f)   (sinc x = sin x / x).
double trapezoid_residual_ratio(const ShapedLaw& law, double f_hz);

// The analysis of `request`'s move (its kind, law and shaper settings are not used): both ends, the
// frequencies along the path, and the zero dynamics along it, choosing the controlled point as
// request.point_choice says (kUnstableZeroDynamics when no point is stable; the report says why).
Status analyse_move(const Robot& robot, const MoveRequest& request, MoveAnalysis& analysis, PlanReport& report);
// A law for an analysed move: request.kind, T/α or limits, shaper; cheap (no equilibrium solved).
Status plan_law(const MoveRequest& request, const MoveAnalysis& analysis, Plan& plan, PlanReport& report);
// Both in one call.
Status plan_move(const Robot& robot, const MoveRequest& request, Plan& plan, PlanReport& report);

}  // namespace cdpr
