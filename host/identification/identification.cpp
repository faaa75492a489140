#include "cdpr/host/identification/identification.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <random>

#include <ceres/ceres.h>
#include <Eigen/Dense>
#include <fmt/format.h>

#include "cdpr/statics/hanging_guess.hpp"
#include "cdpr/host/identification/row_model.hpp"

namespace cdpr::host {
namespace {

std::vector<double> flatten(const ParameterLayout& L, double const* const* blocks) {
  std::vector<double> flat(L.total);
  for (std::size_t b = 0; b < L.tiers.size(); ++b)
    for (int k = 0; k < L.size[b]; ++k) flat[L.offset[b] + k] = blocks[b][k];
  return flat;
}

// One row: its kept measured frequencies, then its pose (6) and tensions (n) when measured.
class RowCost : public ceres::CostFunction {
 public:
  RowCost(const Robot& base, const ParameterLayout& L, const ExperimentRow& row, std::vector<int> kept,
          const IdentSettings& s, const Vec6<double>& guess)
      : base_(base), L_(L), row_(row), kept_(std::move(kept)), s_(s), guess_(guess) {
    set_num_residuals(static_cast<int>(kept_.size()) + (row.has_pose ? 6 : 0) + (row.has_tensions ? row.n_cables : 0));
    for (int size : L.size) mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::vector<double> flat = flatten(L_, parameters);
    RowModel m;
    if (solve_row(base_, L_, flat.data(), row_, guess_, m) != Status::kOk) return false;
    guess_ = m.analysis.pose;
    const bool jac = jacobians != nullptr;
    if (jac && row_jacobian(base_, L_, flat.data(), row_, m) != Status::kOk) return false;
    int r = 0;
    auto put = [&](int rr, double value, const Eigen::RowVectorXd* d) {
      residuals[rr] = value;
      if (!jac) return;
      for (std::size_t b = 0; b < L_.tiers.size(); ++b)
        if (jacobians[b])
          for (int k = 0; k < L_.size[b]; ++k) jacobians[b][rr * L_.size[b] + k] = (*d)[L_.offset[b] + k];
    };
    for (int q : kept_) {
      const int j = row_.mode[q];
      const double sigma = s_.sigma_rel > 0.0 ? s_.sigma_rel * row_.f_exp[q] : s_.sigma_f;
      const Eigen::RowVectorXd d = jac ? Eigen::RowVectorXd(m.df.row(j) / sigma) : Eigen::RowVectorXd();
      put(r++, (m.f[j] - row_.f_exp[q]) / sigma, &d);
    }
    if (row_.has_pose)
      for (int k = 0; k < 6; ++k) {
        const Eigen::RowVectorXd d = jac ? Eigen::RowVectorXd(m.dpose.row(k) / s_.sigma_pose) : Eigen::RowVectorXd();
        put(r++, (m.analysis.pose[k] - row_.pose[k]) / s_.sigma_pose, &d);
      }
    if (row_.has_tensions)
      for (int i = 0; i < row_.n_cables; ++i) {
        const Eigen::RowVectorXd d =
            jac ? Eigen::RowVectorXd(m.dtensions.row(i) / s_.sigma_tension) : Eigen::RowVectorXd();
        put(r++, (m.analysis.tensions[i] - row_.tensions[i]) / s_.sigma_tension, &d);
      }
    return true;
  }

 private:
  const Robot& base_;
  const ParameterLayout& L_;
  const ExperimentRow& row_;
  std::vector<int> kept_;
  const IdentSettings& s_;
  mutable Vec6<double> guess_;  // the last equilibrium: the next solve starts there
};

// (p − p₀)/σ for one block.
class PriorCost : public ceres::CostFunction {
 public:
  PriorCost(std::vector<double> p0, std::vector<double> sigma) : p0_(std::move(p0)), sigma_(std::move(sigma)) {
    set_num_residuals(static_cast<int>(p0_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(p0_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(p0_.size());
    for (int k = 0; k < n; ++k) residuals[k] = (parameters[0][k] - p0_[k]) / sigma_[k];
    if (jacobians && jacobians[0])
      for (int i = 0; i < n; ++i)
        for (int k = 0; k < n; ++k) jacobians[0][i * n + k] = i == k ? 1.0 / sigma_[k] : 0.0;
    return true;
  }

 private:
  std::vector<double> p0_, sigma_;
};

class Progress : public ceres::IterationCallback {
 public:
  explicit Progress(const std::function<void(int, double)>& f) : f_(f) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (f_) f_(s.iteration, s.cost);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<void(int, double)>& f_;
};

std::vector<double> prior_sigma(const ParameterLayout& L, std::size_t b, const std::vector<double>& p0,
                                const Robot& robot, const IdentSettings& s) {
  std::vector<double> sig(L.size[b]);
  double v = 0.0;
  switch (L.tiers[b]) {
    case Tier::kCom:
      v = s.prior_com;
      break;
    case Tier::kInertia: {
      double big = 0.0;
      for (int k = 0; k < 6; ++k) big = std::max(big, std::fabs(p0[L.offset[b] + k]));
      v = s.prior_inertia * big;
      break;
    }
    case Tier::kGravity:
      v = s.prior_gravity;
      break;
    case Tier::kMass:
      v = s.prior_mass * robot.mass;
      break;
    case Tier::kOffsets:
      v = s.prior_offset;
      break;
    case Tier::kAttachments:
      v = s.prior_attachment;
      break;
    case Tier::kPulleys:
      v = s.prior_pulley;
      break;
    case Tier::kRadii:
      v = s.prior_radius;
      break;
  }
  std::fill(sig.begin(), sig.end(), v * s.prior_scale);
  return sig;
}

}  // namespace

std::vector<double> prior_sigmas(const Robot& robot, const ParameterLayout& L, const IdentSettings& s) {
  const std::vector<double> p0 = initial_parameters(robot, L);
  std::vector<double> out;
  for (std::size_t b = 0; b < L.tiers.size(); ++b) {
    const std::vector<double> sig = prior_sigma(L, b, p0, robot, s);
    out.insert(out.end(), sig.begin(), sig.end());
  }
  return out;
}

std::vector<double> predict_row(const Robot& robot, const std::vector<double>& offsets, const ExperimentRow& row) {
  std::vector<double> out(row.f_exp.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> off = offsets;
  off.resize(robot.n, 0.0);
  Robot sub;
  VecN<double> l;
  if (row_robot<double>(robot, off.data(), row, sub, l) != Status::kOk) return out;
  EquilibriumAnalysis a;
  if (analyse_at_lengths(sub, l, row_initial_guess(robot, row), AnalysisOptions{}, a) != Status::kOk || !a.modal.stable)
    return out;
  for (std::size_t q = 0; q < row.f_exp.size(); ++q)
    if (row.mode[q] < a.modal.lambda) out[q] = a.modal.frequencies_hz[row.mode[q]];
  return out;
}

namespace {

// Every row at the initial parameters: its equilibrium (the rows' first guesses from here), and which
// measured modes are unambiguous (`kept`; the others are counted in res.dropped).
Error initial_rows(const Robot& robot, const std::vector<ExperimentRow>& rows, const ParameterLayout& L,
                   const std::vector<double>& p0, const IdentSettings& s, std::vector<std::vector<int>>& kept,
                   std::vector<Vec6<double>>& guesses, IdentResult& res) {
  kept.assign(rows.size(), {});
  guesses.assign(rows.size(), Vec6<double>::Zero());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const ExperimentRow& row = rows[r];
    RowModel m;
    const Status st = solve_row(robot, L, p0.data(), row, row_initial_guess(robot, row), m);
    if (st != Status::kOk)
      return make_error(
          st, fmt::format("row {} (exp {}): no stable equilibrium at its lengths with the initial robot ({})", row.row,
                          row.exp, status_name(st)));
    guesses[r] = m.analysis.pose;
    for (std::size_t q = 0; q < row.f_exp.size(); ++q) {
      const int j = row.mode[q];
      if (j >= m.analysis.modal.lambda)
        return make_error(Status::kInvalidArgument,
                          fmt::format("row {} (exp {}): measured mode {} but the model has {}", row.row, row.exp, j + 1,
                                      m.analysis.modal.lambda));
      bool ambiguous = false;
      for (int k = 0; k < m.analysis.modal.lambda; ++k) {
        if (k == j || std::find(row.mode.begin(), row.mode.end(), k) != row.mode.end()) continue;
        if (std::fabs(m.f[k] - m.f[j]) < s.degenerate_guard * m.f[j]) ambiguous = true;
      }
      if (ambiguous)
        ++res.dropped;
      else
        kept[r].push_back(static_cast<int>(q));
    }
  }
  return Error::ok();
}

// Each block's prior, and the bounds and manifolds that keep the parameters physical.
void add_priors(ceres::Problem& problem, const Robot& robot, const ParameterLayout& L, const std::vector<double>& p0,
                const IdentSettings& s, std::vector<std::vector<double>>& blocks, const std::vector<double*>& ptr) {
  for (std::size_t b = 0; b < L.tiers.size(); ++b) {
    problem.AddResidualBlock(new PriorCost(blocks[b], prior_sigma(L, b, p0, robot, s)), nullptr, ptr[b]);
    switch (L.tiers[b]) {
      case Tier::kGravity:
        problem.SetManifold(ptr[b], new ceres::SphereManifold<3>());
        break;
      case Tier::kInertia:  // the Cholesky factor's diagonal stays positive: SPD
        for (int k : {0, 2, 5}) problem.SetParameterLowerBound(ptr[b], k, 0.05 * blocks[b][k]);
        break;
      case Tier::kMass:
        problem.SetParameterLowerBound(ptr[b], 0, 0.1 * robot.mass);
        break;
      case Tier::kRadii:
        for (int i = 0; i < L.size[b]; ++i) problem.SetParameterLowerBound(ptr[b], i, 1e-3);
        break;
      default:
        break;
    }
  }
}

void solve(ceres::Problem& problem, const IdentSettings& s, ceres::Solver::Summary& summary) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = s.max_iterations;
  options.function_tolerance = 1e-10;
  options.parameter_tolerance = 1e-10;
  options.gradient_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  Progress progress(s.progress);
  if (s.progress) options.callbacks.push_back(&progress);
  ceres::Solve(options, &problem, &summary);
}

// The data cost alone (the reduced χ²), and the data Jacobian (tangent space, columns scaled by the
// priors' σ) for observability: its singular values, the weakest direction, the unobservable ones.
void observability(ceres::Problem& problem, const std::vector<ceres::ResidualBlockId>& data_blocks, const Robot& robot,
                   const std::vector<double>& p0, const IdentSettings& s, IdentResult& res) {
  const ParameterLayout& L = res.layout;
  ceres::Problem::EvaluateOptions eo;
  eo.residual_blocks = data_blocks;
  eo.apply_loss_function = false;  // χ² and the Jacobian of the plain residuals
  double cost = 0.0;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, &cost, nullptr, nullptr, &crs);
  const int P = L.total;
  res.chi2_reduced = 2.0 * cost / std::max(1, res.residuals - P);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) J(i, crs.cols[k]) = crs.values[k];
  // Columns in tangent order; their names and the priors' σ (a column per tangent direction).
  std::vector<std::string> names;
  std::vector<double> scale;
  for (std::size_t b = 0; b < L.tiers.size(); ++b) {
    const std::vector<double> sig = prior_sigma(L, b, p0, robot, s);
    if (L.tiers[b] == Tier::kGravity) {
      names.push_back("gravity.tilt1");
      names.push_back("gravity.tilt2");
      scale.push_back(sig[0]);
      scale.push_back(sig[0]);
    } else {
      for (int k = 0; k < L.size[b]; ++k) {
        names.push_back(L.names[L.offset[b] + k]);
        scale.push_back(sig[k]);
      }
    }
  }
  for (int c = 0; c < J.cols() && c < static_cast<int>(scale.size()); ++c) J.col(c) *= scale[c];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinV);
  res.singular_values = svd.singularValues();
  const int last = static_cast<int>(res.singular_values.size()) - 1;
  auto describe = [&](int i) {
    const Eigen::VectorXd v = svd.matrixV().col(i);
    std::vector<int> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return std::fabs(v[a]) > std::fabs(v[b]); });
    std::string d;
    for (int k = 0; k < std::min<int>(4, v.size()); ++k)
      if (std::fabs(v[idx[k]]) > 0.15) d += fmt::format("{}{:+.2f} {}", d.empty() ? "" : " ", v[idx[k]], names[idx[k]]);
    return d;
  };
  if (last < 0) return;
  res.weakest_direction = describe(last);
  for (int i = 0; i <= last; ++i)
    if (res.singular_values[i] < 1e-6 * res.singular_values[0])
      res.unobservable.push_back(fmt::format("{} (singular value {:.2e} of {:.2e}: held by its prior)", describe(i),
                                             res.singular_values[i], res.singular_values[0]));
}

// σ and correlations: the covariance of the whitened problem (data and priors), scaled by the
// reduced χ² of the data when it is above 1 (the stated σ_f too small), never below: a fit that
// happens to land closer than σ_f says does not make the parameters known better than σ_f allows
// (with χ² = 0.24 a calibration's CoM error stood at 2.9 of its shrunk σ).
void parameter_sigmas(ceres::Problem& problem, const std::vector<double*>& ptr, const std::vector<double>& p0,
                      IdentResult& res) {
  const ParameterLayout& L = res.layout;
  res.parameters.resize(L.total);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(L.total, L.total, std::numeric_limits<double>::quiet_NaN());
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  co.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < ptr.size(); ++a)
    for (std::size_t b = a; b < ptr.size(); ++b) pairs.emplace_back(ptr[a], ptr[b]);
  if (covariance.Compute(pairs, &problem)) {
    for (std::size_t a = 0; a < ptr.size(); ++a)
      for (std::size_t b = a; b < ptr.size(); ++b) {
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> blk(L.size[a], L.size[b]);
        covariance.GetCovarianceBlock(ptr[a], ptr[b], blk.data());
        cov.block(L.offset[a], L.offset[b], L.size[a], L.size[b]) = blk;
        cov.block(L.offset[b], L.offset[a], L.size[b], L.size[a]) = blk.transpose();
      }
  }
  const double scale = std::sqrt(std::max(res.chi2_reduced, 1.0));
  res.correlation.resize(L.total, L.total);
  for (int i = 0; i < L.total; ++i) {
    res.parameters[i] = {L.names[i], p0[i], res.flat[i], std::sqrt(std::max(0.0, cov(i, i))) * scale};
    for (int k = 0; k < L.total; ++k) res.correlation(i, k) = cov(i, k) / std::sqrt(cov(i, i) * cov(k, k));
  }
}

// No tier to fit (a model selection may choose none): the robot file's values are the estimate; the
// data's χ² at them is still reported.
Error hold_everything(const Robot& robot, const std::vector<ExperimentRow>& rows, const ParameterLayout& L,
                      const std::vector<std::vector<int>>& kept, const std::vector<Vec6<double>>& guesses,
                      const IdentSettings& s, IdentResult& res) {
  double cost = 0.0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    RowCost c(robot, L, rows[r], kept[r], s, guesses[r]);
    std::vector<double> e(c.num_residuals());
    if (e.empty() || !c.Evaluate(nullptr, e.data(), nullptr)) continue;
    res.residuals += c.num_residuals();
    for (double v : e) cost += 0.5 * v * v;
  }
  res.termination = "NO_PARAMETERS";
  res.converged = true;
  res.initial_cost = res.final_cost = cost;
  res.chi2_reduced = 2.0 * cost / std::max(1, res.residuals);
  res.robot = robot;
  res.offsets.assign(robot.n, 0.0);
  return Error::ok();
}

}  // namespace

Error identify(const Robot& robot, const std::vector<ExperimentRow>& rows, const IdentSettings& s, IdentResult& res) {
  res = IdentResult{};
  res.layout = make_layout(robot, s.tiers);
  const ParameterLayout& L = res.layout;
  const std::vector<double> p0 = initial_parameters(robot, L);
  if (!(s.sigma_f > 0.0) || !(s.sigma_rel >= 0.0) || !(s.prior_scale > 0.0) || rows.empty())
    return make_error(Status::kInvalidArgument,
                      "identification: sigma_f and prior_scale must be positive, and there must be rows");
  std::vector<std::vector<int>> kept;
  std::vector<Vec6<double>> guesses;
  if (Error e = initial_rows(robot, rows, L, p0, s, kept, guesses, res)) return e;
  if (L.tiers.empty()) return hold_everything(robot, rows, L, kept, guesses, s, res);
  std::vector<std::vector<double>> blocks(L.tiers.size());
  std::vector<double*> ptr(L.tiers.size());
  for (std::size_t b = 0; b < L.tiers.size(); ++b) {
    blocks[b].assign(p0.begin() + L.offset[b], p0.begin() + L.offset[b] + L.size[b]);
    ptr[b] = blocks[b].data();
  }
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> data_blocks;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    auto* cost = new RowCost(robot, L, rows[r], kept[r], s, guesses[r]);
    if (cost->num_residuals() == 0) {
      delete cost;
      continue;
    }
    res.residuals += cost->num_residuals();
    ceres::LossFunction* loss = s.huber > 0.0 ? new ceres::HuberLoss(s.huber) : nullptr;
    data_blocks.push_back(problem.AddResidualBlock(cost, loss, ptr));
  }
  if (data_blocks.empty()) return make_error(Status::kInvalidArgument, "identification: no usable measurement");
  add_priors(problem, robot, L, p0, s, blocks, ptr);
  ceres::Solver::Summary summary;
  solve(problem, s, summary);
  res.termination = ceres::TerminationTypeToString(summary.termination_type);
  res.iterations = static_cast<int>(summary.iterations.size());
  res.initial_cost = summary.initial_cost;
  res.final_cost = summary.final_cost;
  res.converged = summary.termination_type == ceres::CONVERGENCE;
  res.flat.resize(L.total);
  for (std::size_t b = 0; b < L.tiers.size(); ++b)
    for (int k = 0; k < L.size[b]; ++k) res.flat[L.offset[b] + k] = blocks[b][k];
  res.robot = identified_robot(robot, L, res.flat, res.offsets);
  observability(problem, data_blocks, robot, p0, s, res);
  parameter_sigmas(problem, ptr, p0, res);
  const RobotError e = validate_robot(res.robot);
  if (!e.ok())
    return make_error(Status::kInvalidRobot, fmt::format("the identified robot is not valid: {}: {}", e.key, e.reason));
  if (!res.converged)
    return make_error(Status::kNoConvergence, fmt::format("Ceres stopped without converging ({}, {} iterations): {}",
                                                          res.termination, res.iterations, summary.message));
  return Error::ok();
}

}  // namespace cdpr::host
