#include "cdpr/host/identification/nested_cross_validation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace cdpr::host {

const char* criterion_name(SelectionCriterion c) {
  switch (c) {
    case SelectionCriterion::kMean:
      return "mean";
    case SelectionCriterion::kMax:
      return "max";
    case SelectionCriterion::kMeanPlusMax:
      return "mean+max";
    case SelectionCriterion::kArchitectureMeanPlusMax:
      return "arch-mean+max";
  }
  return "?";
}

Result<SelectionCriterion> parse_criterion(const std::string& name) {
  for (SelectionCriterion c : {SelectionCriterion::kMean, SelectionCriterion::kMax, SelectionCriterion::kMeanPlusMax,
                               SelectionCriterion::kArchitectureMeanPlusMax})
    if (name == criterion_name(c)) return c;
  return make_error(Status::kInvalidArgument,
                    fmt::format("criterion '{}': one of mean, max, mean+max, arch-mean+max", name));
}

std::string tiers_label(const std::vector<Tier>& tiers) {
  if (tiers.empty()) return "none";
  std::string s;
  for (Tier t : tiers) s += (s.empty() ? "" : "+") + std::string(tier_name(t));
  return s;
}

namespace {

double criterion_value(SelectionCriterion c, const CrossValidation& cv) {
  switch (c) {
    case SelectionCriterion::kMean:
      return cv.mean_identified;
    case SelectionCriterion::kMax:
      return cv.max_identified;
    case SelectionCriterion::kMeanPlusMax:
      return cv.mean_identified + cv.max_identified;
    case SelectionCriterion::kArchitectureMeanPlusMax: {
      double sum = 0.0;
      int count = 0;
      for (const ArchitectureError& a : cv.architectures)
        if (a.measured) {
          sum += a.mean_identified + a.max_identified;
          ++count;
        }
      return count ? sum / count : std::numeric_limits<double>::infinity();
    }
  }
  return cv.mean_identified + cv.max_identified;
}

// One candidate through the inner folds (the same folds for every candidate: `seed` fixed, so the
// scores differ by the candidate alone). A failed fit scores infinity and says why: the selection
// goes on without it rather than failing the whole run.
CandidateScore score_candidate(const Robot& robot, const std::vector<ExperimentRow>& rows, const IdentSettings& base,
                               const SelectionSettings& sel, unsigned seed, const std::vector<Tier>& tiers,
                               double prior_scale, std::vector<int>& fold_of) {
  CandidateScore c;
  c.tiers = tiers;
  c.prior_scale = prior_scale;
  IdentSettings s = base;
  s.tiers = tiers;
  s.prior_scale = prior_scale;
  s.progress = nullptr;
  Result<CrossValidation> cv = cross_validate(robot, rows, s, sel.inner_folds, seed);
  if (!cv) {
    c.note = cv.error().message;
    return c;
  }
  fold_of = cv->fold_of;
  c.mean = cv->mean_identified;
  c.max = cv->max_identified;
  c.score = criterion_value(sel.criterion, *cv);
  return c;
}

bool beats(double candidate, double current, double min_gain) {
  return candidate < current * (1.0 - min_gain);
}

}  // namespace

Result<ModelSelection> select_model(const Robot& robot, const std::vector<ExperimentRow>& rows,
                                    const IdentSettings& base, const SelectionSettings& sel, unsigned seed) {
  const int n = static_cast<int>(rows.size());
  if (sel.prior_scales.empty() ||
      std::any_of(sel.prior_scales.begin(), sel.prior_scales.end(), [](double v) { return !(v > 0.0); }))
    return make_error(Status::kInvalidArgument, "model selection: at least one prior scale, every one positive");
  if (sel.inner_folds < 2 || sel.inner_folds > n)
    return make_error(Status::kInvalidArgument,
                      fmt::format("model selection: inner folds between 2 and the number of rows ({})", n));
  if (!(sel.min_gain >= 0.0 && sel.min_gain < 1.0))
    return make_error(Status::kInvalidArgument, "model selection: min_gain in [0, 1)");
  // Nothing fitted: the reference every tier must beat (its prior scale is moot; reported as 1, the
  // priors as stated, when the grid has it).
  const double none_scale = std::find(sel.prior_scales.begin(), sel.prior_scales.end(), 1.0) != sel.prior_scales.end()
                                ? 1.0
                                : sel.prior_scales.front();
  ModelSelection out;
  CandidateScore current = score_candidate(robot, rows, base, sel, seed, {}, none_scale, out.fold_of);
  out.tried.push_back(current);
  if (!std::isfinite(current.score))
    return make_error(Status::kInvalidArgument, "model selection: the robot file itself fails: " + current.note);
  // Forward selection over the pool, each candidate set at every prior scale of the grid (the scale
  // applies to the whole set, so the last round has tried every scale of the chosen set too). Why
  // jointly: tiers chosen at scale 1 and only then tightened were all-or-nothing on the real rows
  // (inertia at scale 1 moved the worst held-out row from 6.10 % to 6.94 %, nothing fitted left the
  // mean where it was), while inertia under a tight prior lowers every architecture's held-out mean.
  for (;;) {
    CandidateScore best;
    for (Tier t : sel.pool) {
      if (std::find(current.tiers.begin(), current.tiers.end(), t) != current.tiers.end()) continue;
      std::vector<Tier> tiers = current.tiers;
      tiers.push_back(t);
      for (double p : sel.prior_scales) {
        std::vector<int> unused;
        CandidateScore c = score_candidate(robot, rows, base, sel, seed, tiers, p, unused);
        out.tried.push_back(c);
        if (c.score < best.score) best = c;
      }
    }
    if (!beats(best.score, current.score, sel.min_gain)) break;
    current = best;
  }
  // The prior scale of the chosen set: the tightest the best does not beat by min_gain (a looser prior
  // is taken, like a tier, only for a gain above the folds' noise; the rule of one standard error).
  CandidateScore tightest = current;
  for (const CandidateScore& c : out.tried)
    if (c.tiers == current.tiers && c.prior_scale < tightest.prior_scale &&
        !beats(current.score, c.score, sel.min_gain))
      tightest = c;
  current = tightest;
  out.tiers = current.tiers;
  out.prior_scale = current.prior_scale;
  out.score = current.score;
  return out;
}

Result<NestedCrossValidation> nested_cross_validate(const Robot& robot, const std::vector<ExperimentRow>& rows,
                                                    const IdentSettings& base, const SelectionSettings& sel,
                                                    int outer_folds, unsigned seed) {
  NestedCrossValidation out;
  // The fit of an outer fold: select on its training rows alone (they are all select_model is given),
  // then fit the chosen model on all of them.
  const FoldFit fit = [&](int f, const std::vector<ExperimentRow>& train, const std::vector<int>& train_index,
                          FoldModel& model) -> Error {
    // The inner folds' own shuffle: another seed than the outer one's.
    Result<ModelSelection> chosen = select_model(robot, train, base, sel, seed * 7919u + 104729u * (f + 1u));
    if (!chosen) return chosen.error();
    OuterFold of;
    of.fold = f;
    of.selection = std::move(chosen).value();
    of.inner_rows = train_index;
    IdentSettings s = base;
    s.tiers = of.selection.tiers;
    s.prior_scale = of.selection.prior_scale;
    s.progress = nullptr;
    if (const Error e = identify_fold(robot, train, s, model)) return e;
    model.note = fmt::format("chose {} at prior scale {:g} (inner {} {:.3f}); {}", tiers_label(s.tiers), s.prior_scale,
                             criterion_name(sel.criterion), of.selection.score, model.note);
    out.folds.push_back(std::move(of));
    return Error::ok();
  };
  Result<CrossValidation> cv = cross_validate_with(robot, rows, outer_folds, seed, fit);
  if (!cv) return cv.error();
  out.outer = std::move(cv).value();
  for (OuterFold& of : out.folds)
    for (int r = 0; r < static_cast<int>(rows.size()); ++r)
      if (out.outer.fold_of[r] == of.fold) of.held_out.push_back(r);
  return out;
}

}  // namespace cdpr::host
