#include "cdpr/host/calibration/calibration_plan.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/config/workspace_region.hpp"
#include "cdpr/host/identification/row_model.hpp"

namespace cdpr::host {
namespace {

struct Candidate {
  CalibrationPose pose;
  Eigen::MatrixXd info;  // P × P: Jᵀ J of its frequencies, whitened by σ_f
};

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> v(n);
  for (int k = 0; k < n; ++k) v[k] = n == 1 ? 0.5 * (a + b) : a + (b - a) * k / (n - 1);
  return v;
}

// A stable equilibrium at `pose`'s controlled coordinates with every cable at `margin` or above.
bool taut_equilibrium(const Robot& robot, const CoordinateSplit& split, const Vec6<double>& pose, double margin,
                      EquilibriumAnalysis& eq) {
  if (analyse_at_controlled(robot, split, pose, AnalysisOptions{}, eq) != Status::kOk) return false;
  return eq.modal.stable && eq.tensions.minCoeff() >= margin && eq.modal.lambda > 0 &&
         eq.modal.frequencies_hz.head(eq.modal.lambda).minCoeff() > 0.0;
}

double log_det(const Eigen::MatrixXd& A) {
  const Eigen::LLT<Eigen::MatrixXd> llt(A);
  if (llt.info() != Eigen::Success) return -1e300;
  return 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
}

// One candidate: its equilibrium and the excitation's start (both stable and taut), and the
// information its frequencies carry about the parameters.
bool evaluate_candidate(const Robot& robot, const CoordinateSplit& split, const Vec6<double>& target,
                        const Vec6<double>& u, const CalibrationSettings& s, const ParameterLayout& layout,
                        const std::vector<double>& flat, Candidate& c) {
  EquilibriumAnalysis eq, start;
  if (!taut_equilibrium(robot, split, target, s.min_tension, eq)) return false;
  const Vec6<double> approach = eq.pose - s.step * u;
  if (!taut_equilibrium(robot, split, approach, s.min_tension, start)) return false;
  ExperimentRow row;
  row.n_cables = robot.n;
  for (int i = 0; i < robot.n; ++i) row.cables[i] = i;
  row.lengths = eq.lengths;
  const int lambda = eq.modal.lambda;
  for (int j = 0; j < lambda; ++j) {
    row.f_exp.push_back(eq.modal.frequencies_hz[j]);
    row.mode.push_back(j);
  }
  row.has_guess = true;
  row.pose = eq.pose;
  RowModel rm;
  if (solve_row(robot, layout, flat.data(), row, eq.pose, rm) != Status::kOk) return false;
  if (row_jacobian(robot, layout, flat.data(), row, rm) != Status::kOk) return false;
  Eigen::MatrixXd J = rm.df;
  for (int j = 0; j < lambda; ++j) {
    const double sigma = s.ident.sigma_rel > 0.0 ? s.ident.sigma_rel * rm.f[j] : s.ident.sigma_f;
    J.row(j) /= sigma;
  }
  if (!J.allFinite()) return false;
  c.pose.pose = eq.pose;
  c.pose.approach = start.pose;
  c.pose.lengths = eq.lengths;
  c.pose.frequencies = eq.modal.frequencies_hz.head(lambda);
  c.info = J.transpose() * J;
  return true;
}

// Random sets of as many poses, for comparison.
void random_sets(const std::vector<Candidate>& cands, const Eigen::MatrixXd& A0, const CalibrationSettings& s,
                 CalibrationPlan& plan) {
  std::mt19937_64 rng(s.seed);
  std::vector<int> index(cands.size());
  double sum = 0.0, best_random = -1e300;
  for (int r = 0; r < s.random_sets; ++r) {
    for (std::size_t c = 0; c < index.size(); ++c) index[c] = static_cast<int>(c);
    std::shuffle(index.begin(), index.end(), rng);
    Eigen::MatrixXd B = A0;
    for (int k = 0; k < s.poses; ++k) B += cands[index[k]].info;
    const double ld = log_det(B);
    sum += ld;
    best_random = std::max(best_random, ld);
  }
  plan.log_det_random_mean = s.random_sets > 0 ? sum / s.random_sets : 0.0;
  plan.log_det_random_max = s.random_sets > 0 ? best_random : 0.0;
}

// The pose's excitation through the program's check (its duration: the pose's shortest period).
// Not stretched where refused: a pose whose 1.5-times-longer excitation passed the model's tension
// margin left a cable of the true 4-cable robot at 0.9 N.
Error check_excitation(const ExcitationCheck& check, CalibrationPose& pose) {
  return check ? check(pose.approach, pose.pose, pose.step_time) : Error::ok();
}

}  // namespace

void RefusalTally::add(const Error& e) {
  ++total_;
  for (Cause& c : causes_)
    if (c.status == e.status) {
      ++c.count;
      return;
    }
  causes_.push_back({e.status, 1, e.message});
}

std::string RefusalTally::text() const {
  std::string out;
  for (const Cause& c : causes_)
    out += (out.empty() ? "" : "; ") + std::to_string(c.count) + " for " + status_message(c.status) +
           " (the first: " + c.first + ")";
  return out;
}

Error check_calibration_settings(const CalibrationSettings& s) {
  const auto bad = [](const char* what) { return make_error(Status::kInvalidArgument, what); };
  if (s.poses < 1 || s.poses > 200) return bad("poses: 1 to 200");
  if (s.grid < 2 || s.grid > 50) return bad("grid: 2 to 50 per axis");
  if (s.random_sets < 0 || s.random_sets > 10000) return bad("random sets: 0 to 10000");
  if (s.spares < 0 || s.spares > 200) return bad("spares: 0 to 200");
  if (!std::isfinite(s.step) || !(s.step > 0.0) || s.step > 0.2) return bad("excitation step: (0, 0.2] m");
  if (!std::isfinite(s.step_time) || s.step_time < 0.0 || s.step_time > 5.0)
    return bad("excitation time: [0, 5] s (0: from the natural periods)");
  if (!std::isfinite(s.settle) || s.settle < 0.0 || s.settle > 60.0) return bad("settle: [0, 60] s");
  if (!std::isfinite(s.record) || s.record < 2.0 || s.record > 120.0) return bad("record: [2, 120] s");
  if (!std::isfinite(s.min_tension) || s.min_tension < 0.0) return bad("minimum tension: >= 0 N");
  if (s.ident.tiers.empty()) return bad("no parameters to identify");
  for (const auto& [range, what] :
       {std::pair{&s.x, "region x"}, std::pair{&s.y, "region y"}, std::pair{&s.z, "region z"}})
    if (!range->empty() && (range->size() != 2 || !std::isfinite((*range)[0]) || !std::isfinite((*range)[1]) ||
                            !((*range)[0] < (*range)[1])))
      return make_error(Status::kInvalidArgument, std::string(what) + ": MIN MAX, finite, MIN < MAX (m)");
  return Error::ok();
}

Result<CalibrationPlan> plan_calibration(const Robot& robot, const CoordinateSplit& split, const CalibrationSettings& s,
                                         const ExcitationCheck& check) {
  if (const Error e = check_calibration_settings(s)) return make_error(e.status, "calibration: " + e.message);
  if (split.n != robot.n) return make_error(Status::kInvalidArgument, "calibration: the controlled coordinates");
  // The step: along every controlled position coordinate at once.
  Vec6<double> u = Vec6<double>::Zero();
  for (int k = 0; k < robot.n; ++k)
    if (split.dependent_at(k) < 3) u[split.dependent_at(k)] = 1.0;
  if (u.squaredNorm() == 0.0) return make_error(Status::kInvalidArgument, "calibration: no controlled position");
  u.normalize();

  std::vector<double> xr = s.x, yr = s.y, zs = s.z;
  default_workspace_ranges(robot, xr, yr, zs);
  const bool y_controlled = std::find(split.order, split.order + robot.n, 1) != split.order + robot.n;
  const std::vector<double> xs = linspace(xr.front(), xr.back(), s.grid);
  const std::vector<double> ys = y_controlled ? linspace(yr.front(), yr.back(), s.grid) : std::vector<double>{0.0};
  const std::vector<double> heights =
      robot.n == 2 ? linspace(zs.front(), zs.back(), s.grid) : linspace(zs.front(), zs.back(), std::max(3, s.grid / 3));

  const ParameterLayout layout = make_layout(robot, s.ident.tiers);
  const std::vector<double> flat = initial_parameters(robot, layout);
  const std::vector<double> prior = prior_sigmas(robot, layout, s.ident);
  const int P = layout.total;

  CalibrationPlan plan;
  std::vector<Candidate> cands;
  for (double z : heights)
    for (double y : ys)
      for (double x : xs) {
        ++plan.candidates;
        Vec6<double> target = Vec6<double>::Zero();
        target[0] = x;
        target[1] = y;
        target[2] = z;
        Candidate c;
        if (evaluate_candidate(robot, split, target, u, s, layout, flat, c)) cands.push_back(std::move(c));
      }
  plan.feasible = static_cast<int>(cands.size());
  if (plan.feasible < s.poses)
    return make_error(Status::kNoConvergence,
                      "calibration: " + std::to_string(plan.feasible) + " of " + std::to_string(plan.candidates) +
                          " candidate poses are stable with every cable above " + std::to_string(s.min_tension) +
                          " N (the excitation's start as well); " + std::to_string(s.poses) + " are asked for");

  // The excitation's duration: each pose's shortest natural period (it leaves 0.4 of the step at the
  // highest mode, more below). One period for all, the shortest anywhere (0.086 s on the 2-cable
  // prototype, whose highest mode reaches 11.6 Hz high in its region), jerked the cables of poses
  // whose modes lie at 1.4-5 Hz into ±100 N axial ringing.
  for (Candidate& c : cands)
    c.pose.step_time = s.step_time > 0.0 ? s.step_time : std::max(0.05, 1.0 / c.pose.frequencies.maxCoeff());

  Eigen::MatrixXd A0 = Eigen::MatrixXd::Zero(P, P);
  for (int p = 0; p < P; ++p) A0(p, p) = 1.0 / (prior[p] * prior[p]);
  plan.log_det_prior = log_det(A0);
  // Greedy D-optimal choice: each pose the one that adds most to log det (a pose may not repeat);
  // a candidate whose excitation the program refuses is never tried again.
  Eigen::MatrixXd A = A0;
  std::vector<bool> used(cands.size(), false);
  double current = plan.log_det_prior;
  // Then as many spares, by the same rule, for the poses the visiting chain will leave out.
  const int wanted = s.poses + s.spares;
  while (static_cast<int>(plan.poses.size() + plan.spares.size()) < wanted) {
    int best = -1;
    double best_ld = -1e300;
    for (std::size_t c = 0; c < cands.size(); ++c) {
      if (used[c]) continue;
      const double ld = log_det(A + cands[c].info);
      if (ld > best_ld) {
        best_ld = ld;
        best = static_cast<int>(c);
      }
    }
    if (best < 0 && static_cast<int>(plan.poses.size()) >= s.poses) break;  // fewer spares
    if (best < 0)
      return make_error(Status::kRefused,
                        "calibration: " + std::to_string(plan.poses.size()) + " of the " + std::to_string(s.poses) +
                            " poses asked for have an excitation the move check accepts: of " +
                            std::to_string(plan.feasible) + " feasible candidates, " + std::to_string(plan.refused) +
                            " excitations are refused, " + plan.refusals.text() +
                            " (fewer --poses, a smaller --excitation-step, or another --calibration-region)");
    used[best] = true;
    if (const Error refused = check_excitation(check, cands[best].pose)) {
      ++plan.refused;
      plan.refusals.add(refused);
      continue;
    }
    A += cands[best].info;
    cands[best].pose.gain = best_ld - current;
    current = best_ld;
    if (static_cast<int>(plan.poses.size()) < s.poses) {
      plan.poses.push_back(cands[best].pose);
      plan.log_det = current;
    } else {
      plan.spares.push_back(cands[best].pose);
    }
  }
  random_sets(cands, A0, s, plan);
  plan.step_time = 1e300;
  for (const CalibrationPose& p : plan.poses) plan.step_time = std::min(plan.step_time, p.step_time);
  return plan;
}

}  // namespace cdpr::host
