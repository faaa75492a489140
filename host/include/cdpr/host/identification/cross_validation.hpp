// Cross-validation of an identification (docs/identification.md): every row predicted by a model
// that never saw it. nested_cross_validation.hpp selects the model with it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/host/identification/identification.hpp"

namespace cdpr::host {

// K-fold cross-validation: folds from a seeded shuffle; per architecture (number of cables) the
// held-out mean and max relative error (%) of the identified model beside the initial robot's.
struct ArchitectureError {
  int cables = 0;
  int measured = 0;
  double mean_initial = 0, max_initial = 0, mean_identified = 0, max_identified = 0;
};
struct CrossValidation {
  int folds = 0;
  unsigned seed = 0;
  std::vector<int> fold_of;  // per row
  std::vector<ArchitectureError> architectures;
  double mean_initial = 0, mean_identified = 0;  // over every held-out frequency
  double max_initial = 0, max_identified = 0;    // over every held-out frequency
  std::vector<std::vector<double>> predicted;    // per row, held-out predictions (paired with f_exp)
  std::vector<std::vector<double>> initial;      // per row, the initial robot's
  std::vector<std::string> notes;                // per fold: termination, cost
};
Result<CrossValidation> cross_validate(const Robot& robot, const std::vector<ExperimentRow>& rows,
                                       const IdentSettings& settings, int folds, unsigned seed);

// What cross_validate and nested_cross_validate share.
// The fold (0-based) of each of `rows` rows: a seeded shuffle dealt round-robin, so fold sizes
// differ by at most one.
std::vector<int> assign_folds(int rows, int folds, unsigned seed);
// A fold's model: what predicts its held-out rows.
struct FoldModel {
  Robot robot;
  std::vector<double> offsets;  // per robot-file cable (empty: none)
  std::string note;
};
// Fits one fold's model from `train`, copies of the rows outside the fold (the fit cannot reach the
// held-out ones); `train_index` are their positions in the rows given to cross_validate_with.
using FoldFit = std::function<Error(int fold, const std::vector<ExperimentRow>& train,
                                    const std::vector<int>& train_index, FoldModel& model)>;
// K-fold cross-validation of any fit: every row predicted by the model of the fold that held it out,
// and by `robot`; the summary per architecture. Fails with the fit's error (prefixed by the fold).
Result<CrossValidation> cross_validate_with(const Robot& robot, const std::vector<ExperimentRow>& rows, int folds,
                                            unsigned seed, const FoldFit& fit);
// The fit cross_validate uses: identify() with `settings` (no tiers: `robot` itself, nothing fitted).
// kNoConvergence is accepted (the estimate so far predicts; the note says so).
Error identify_fold(const Robot& robot, const std::vector<ExperimentRow>& train, const IdentSettings& settings,
                    FoldModel& model);

}  // namespace cdpr::host
