// Model selection by cross-validation, and its honest measure by nested cross-validation.
//   select_model: which tiers to fit, and how tight the priors (IdentSettings::prior_scale), chosen by
//     a K-fold cross-validation of the given rows alone. Forward selection from nothing fitted (the
//     robot file, i.e. every parameter at its prior): each round tries every tier of the pool not yet
//     chosen at every prior scale of the grid, keeps the pair whose inner held-out criterion is
//     lowest, and only if it beats the current choice by `min_gain` (a tier the held-out rows do not
//     support is not fitted: its parameters stay at the robot file's values). The scale of the chosen
//     set is then the tightest that the best does not beat by `min_gain` (one standard error's rule:
//     a wider prior, like a tier, must earn more than the folds' noise).
//   nested_cross_validate: outer folds hold rows out; on each outer training set select_model runs
//     its own inner folds (the outer held-out rows are not in the rows it is given), the chosen model
//     is fitted on the whole outer training set and predicts the outer held-out rows. The error it
//     reports is that of the whole procedure, selection included.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/host/identification/cross_validation.hpp"
#include "cdpr/host/identification/identification.hpp"

namespace cdpr::host {

// What the inner cross-validation minimises, over every inner held-out frequency (relative error, %).
//   kMean: the mean alone (what a plain fit improves; it lets one row get much worse).
//   kMax: the worst frequency alone (one row decides; ties between candidates are common).
//   kMeanPlusMax: mean + max (the default): a candidate must not buy a lower mean with a worse worst
//     row, and among those that leave the worst row alone the mean decides.
//   kArchitectureMeanPlusMax: the same per architecture (number of cables), averaged over them: the
//     worst row of every architecture counts, not only the worst overall. On the authors' rows it
//     chose less and gained less (held-out mean 1.99 % against mean+max's 1.90 %, same maxima).
enum class SelectionCriterion { kMean, kMax, kMeanPlusMax, kArchitectureMeanPlusMax };
const char* criterion_name(SelectionCriterion c);
// "mean", "max", "mean+max", "arch-mean+max"; kInvalidArgument otherwise.
Result<SelectionCriterion> parse_criterion(const std::string& name);

struct SelectionSettings {
  std::vector<Tier> pool{Tier::kCom, Tier::kInertia, Tier::kGravity, Tier::kOffsets};  // tiers it may fit
  // Log-spaced over 2.6 decades: on the real rows the inner folds choose inertia at 0.01 (its prior
  // 0.3 % of the Cholesky factor), where at 0.25-4 it moved the worst held-out row from 6.10 to 6.94 %.
  std::vector<double> prior_scales{0.01, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0};
  int inner_folds = 4;
  SelectionCriterion criterion = SelectionCriterion::kMeanPlusMax;
  // A tier (or a prior wider than the tightest within the best's reach) is taken only when it lowers
  // the criterion by this fraction: differences within the folds' noise do not add parameters or
  // freedom. 5 %: on rows from a robot whose com alone is off (5 mHz noise, 3 inner folds of 24
  // rows), inertia fitted to the noise on top of the com still scored 3 % lower.
  double min_gain = 0.05;
};

struct CandidateScore {
  std::vector<Tier> tiers;
  double prior_scale = 1.0;
  double mean = std::numeric_limits<double>::quiet_NaN();  // inner held-out, %
  double max = std::numeric_limits<double>::quiet_NaN();
  double score = std::numeric_limits<double>::infinity();  // the criterion (infinite: the fit failed)
  std::string note;                                        // why it failed, when it did
};

struct ModelSelection {
  std::vector<Tier> tiers;  // chosen (empty: nothing fitted, the robot file stands)
  double prior_scale = 1.0;
  double score = 0.0;
  std::vector<CandidateScore> tried;  // in the order tried
  std::vector<int> fold_of;           // the inner folds, per row given
};

// The model for `rows` (base: every other setting of the fit; its tiers and prior_scale are what is
// chosen). kInvalidArgument for settings out of range (no scale, inner folds outside 2..rows).
Result<ModelSelection> select_model(const Robot& robot, const std::vector<ExperimentRow>& rows,
                                    const IdentSettings& base, const SelectionSettings& selection, unsigned seed);

struct OuterFold {
  int fold = 0;                 // 0-based
  ModelSelection selection;     // made on `inner_rows` alone
  std::vector<int> inner_rows;  // positions (in the rows given) of the rows the selection saw
  std::vector<int> held_out;    // positions of the rows this fold predicts
};

struct NestedCrossValidation {
  CrossValidation outer;  // the held-out figures of the whole procedure, beside the initial robot's
  std::vector<OuterFold> folds;
};

Result<NestedCrossValidation> nested_cross_validate(const Robot& robot, const std::vector<ExperimentRow>& rows,
                                                    const IdentSettings& base, const SelectionSettings& selection,
                                                    int outer_folds, unsigned seed);

// "com+inertia" ("none" when empty).
std::string tiers_label(const std::vector<Tier>& tiers);

}  // namespace cdpr::host
