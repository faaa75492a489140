#include "cdpr/dynamics/equilibrium_analysis.hpp"

#include <cmath>

namespace cdpr {
namespace {

// Distance between poses for "nearest": metres and radians weighted alike (the platform is ~0.5 m).
double pose_distance(const Vec6<double>& a, const Vec6<double>& b) {
  return (a - b).norm();
}

// Runs `solve(start, eq, kin)` from the guess and, if that does not give a stable equilibrium,
// from the guess with its free angles perturbed; keeps the stable one nearest the guess.
template <class Solve>
Status search(const Robot& robot, const Vec6<double>& guess, const int* free_angles, int free_angle_count,
              const AnalysisOptions& options, Solve&& solve, EquilibriumAnalysis& out) {
  out.slack_cable = -1;
  Status first = Status::kNoConvergence;
  bool have_stable = false, have_any = false;
  double best = 0.0;
  EquilibriumAnalysis candidate;
  const int count = free_angle_count > 3 ? 3 : free_angle_count;
  const int attempts = options.search_stable ? 1 + (1 << count) : 1;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    Vec6<double> start = guess;
    if (attempt > 0) {
      const int pattern = attempt - 1;
      for (int k = 0; k < count; ++k) {
        start[free_angles[k]] += ((pattern >> k) & 1) ? options.restart_angle : -options.restart_angle;
      }
    }
    Equilibrium<double> eq;
    PoseKinematics<double> kin;
    Status st = solve(start, eq, kin);
    if (st == Status::kSlackCable && attempt == 0 && eq.tensions.size() == robot.n) {
      Eigen::Index lowest = 0;
      eq.tensions.minCoeff(&lowest);
      out.slack_cable = static_cast<int>(lowest);
      out.tensions = eq.tensions;  // what the cables would have to pull (the slack one ≤ 0)
    }
    if (st == Status::kOk) {
      candidate.pose = eq.pose;
      candidate.tensions = eq.tensions;
      candidate.lengths = kin.lengths;
      candidate.report = eq.report;
      candidate.restarts = attempt;
      st = analyse_free_motion(robot, kin, eq.tensions, options, candidate);
      if (st == Status::kOk && !candidate.modal.stable) st = Status::kUnstable;
    }
    if (attempt == 0) first = st;
    if (st == Status::kOk) {
      const double d = pose_distance(candidate.pose, guess);
      if (!have_stable || d < best) {
        out = candidate;
        best = d;
        have_stable = true;
      }
      if (attempt == 0) return Status::kOk;  // Newton from the guess found a stable one
    } else if (st == Status::kUnstable && !have_stable && !have_any) {
      out = candidate;  // report the unstable one if nothing better turns up
      have_any = true;
    }
  }
  if (have_stable) return Status::kOk;
  if (have_any) return Status::kUnstable;
  return first;
}

}  // namespace

Status analyse_free_motion(const Robot& robot, const PoseKinematics<double>& kin, const VecN<double>& tensions,
                           const AnalysisOptions& options, EquilibriumAnalysis& out) {
  CoordinateSplit split = options.free_coordinates;
  if (options.choose_free_coordinates) {
    const Status st = choose_split(kin.J, split);
    if (st != Status::kOk) return st;
  }
  Status st = free_motion_matrices(robot, kin, tensions, split, out.free_motion);
  if (st != Status::kOk) return st;
  return modal_analysis(out.free_motion.M_perp, out.free_motion.K_perp, out.modal);
}

Status analyse_at_lengths(const Robot& robot, const VecN<double>& lengths, const Vec6<double>& guess,
                          const AnalysisOptions& options, EquilibriumAnalysis& out) {
  static constexpr int kAngles[3] = {3, 4, 5};
  return search(
      robot, guess, kAngles, 3, options,
      [&](const Vec6<double>& start, Equilibrium<double>& eq, PoseKinematics<double>& kin) {
        return equilibrium_from_lengths(robot, lengths, start, options.newton, eq, kin);
      },
      out);
}

Status analyse_at_controlled(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& pose,
                             const AnalysisOptions& options, EquilibriumAnalysis& out) {
  if (controlled.n != robot.n) return Status::kInvalidArgument;
  int angles[kMaxFree];
  int count = 0;
  for (int j = 0; j < controlled.free_count(); ++j) {
    if (controlled.free_at(j) >= 3) angles[count++] = controlled.free_at(j);
  }
  return search(
      robot, pose, angles, count, options,
      [&](const Vec6<double>& start, Equilibrium<double>& eq, PoseKinematics<double>& kin) {
        return equilibrium_from_controlled(robot, controlled, start, options.newton, eq, kin);
      },
      out);
}

}  // namespace cdpr
