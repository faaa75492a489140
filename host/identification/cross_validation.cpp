// K-fold cross-validation of an identification: the folds, each fold's fit on its training rows, the
// held-out predictions and their summary per architecture.
#include "cdpr/host/identification/cross_validation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <fmt/format.h>

namespace cdpr::host {

std::vector<int> assign_folds(int rows, int folds, unsigned seed) {
  std::vector<int> order(std::max(0, rows));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<int> fold_of(order.size(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) fold_of[order[k]] = static_cast<int>(k) % std::max(1, folds);
  return fold_of;
}

Error identify_fold(const Robot& robot, const std::vector<ExperimentRow>& train, const IdentSettings& s,
                    FoldModel& model) {
  IdentResult res;
  const Error e = identify(robot, train, s, res);
  if (e && e.status != Status::kNoConvergence) return e;
  model.robot = res.robot;
  model.offsets = res.offsets;
  model.note = fmt::format("{} training rows, {} ({} iterations), cost {:.4g} -> {:.4g}", train.size(), res.termination,
                           res.iterations, res.initial_cost, res.final_cost);
  return Error::ok();
}

namespace {

// Per architecture and overall: the held-out mean and max relative error (%) of out.predicted and
// out.initial against every measured frequency both predict.
void summarise_held_out(const std::vector<ExperimentRow>& rows, CrossValidation& out) {
  double sum_i = 0, sum_p = 0;
  int count = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const ExperimentRow& row = rows[r];
    auto it = std::find_if(out.architectures.begin(), out.architectures.end(),
                           [&](const ArchitectureError& a) { return a.cables == row.n_cables; });
    if (it == out.architectures.end()) {
      out.architectures.push_back(ArchitectureError{row.n_cables});
      it = out.architectures.end() - 1;
    }
    for (std::size_t q = 0; q < row.f_exp.size(); ++q) {
      const double ei = 100.0 * std::fabs(out.initial[r][q] - row.f_exp[q]) / row.f_exp[q];
      const double ep = 100.0 * std::fabs(out.predicted[r][q] - row.f_exp[q]) / row.f_exp[q];
      if (!std::isfinite(ei) || !std::isfinite(ep)) continue;
      ++it->measured;
      it->mean_initial += ei;
      it->mean_identified += ep;
      it->max_initial = std::max(it->max_initial, ei);
      it->max_identified = std::max(it->max_identified, ep);
      out.max_initial = std::max(out.max_initial, ei);
      out.max_identified = std::max(out.max_identified, ep);
      sum_i += ei;
      sum_p += ep;
      ++count;
    }
  }
  for (ArchitectureError& a : out.architectures)
    if (a.measured) {
      a.mean_initial /= a.measured;
      a.mean_identified /= a.measured;
    }
  std::sort(out.architectures.begin(), out.architectures.end(),
            [](const ArchitectureError& a, const ArchitectureError& b) { return a.cables > b.cables; });
  if (count) {
    out.mean_initial = sum_i / count;
    out.mean_identified = sum_p / count;
  }
}

}  // namespace

Result<CrossValidation> cross_validate_with(const Robot& robot, const std::vector<ExperimentRow>& rows, int folds,
                                            unsigned seed, const FoldFit& fit) {
  CrossValidation out;
  const int n = static_cast<int>(rows.size());
  if (folds < 2 || folds > n)
    return make_error(Status::kInvalidArgument, fmt::format("folds: between 2 and the number of rows ({})", n));
  out.folds = folds;
  out.seed = seed;
  out.fold_of = assign_folds(n, folds, seed);
  out.predicted.assign(n, {});
  out.initial.assign(n, {});
  for (int r = 0; r < n; ++r) out.initial[r] = predict_row(robot, {}, rows[r]);
  for (int f = 0; f < folds; ++f) {
    std::vector<ExperimentRow> train;
    std::vector<int> train_index;
    for (int r = 0; r < n; ++r)
      if (out.fold_of[r] != f) {
        train.push_back(rows[r]);
        train_index.push_back(r);
      }
    FoldModel model;
    if (const Error e = fit(f, train, train_index, model))
      return make_error(e.status, fmt::format("fold {}: {}", f + 1, e.message));
    out.notes.push_back(fmt::format("fold {}: {}", f + 1, model.note));
    for (int r = 0; r < n; ++r)
      if (out.fold_of[r] == f) out.predicted[r] = predict_row(model.robot, model.offsets, rows[r]);
  }
  summarise_held_out(rows, out);
  return out;
}

Result<CrossValidation> cross_validate(const Robot& robot, const std::vector<ExperimentRow>& rows,
                                       const IdentSettings& s, int folds, unsigned seed) {
  return cross_validate_with(robot, rows, folds, seed,
                             [&](int, const std::vector<ExperimentRow>& train, const std::vector<int>&,
                                 FoldModel& model) { return identify_fold(robot, train, s, model); });
}

}  // namespace cdpr::host
