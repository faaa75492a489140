// Model selection by inner cross-validation and its measure by nested cross-validation
// (host/identification/nested_cross_validation.hpp):
//   - the fold machinery never hands a held-out row to the fit (by construction: the fit gets copies
//     of the training rows; checked with a spy, and by corrupting an outer fold's held-out rows, which
//     must not change that fold's selection by a bit);
//   - rows from a robot whose centre of mass alone is off: the selection fits the com and nothing
//     else (inertia, gravity, offsets stay at the file's values), on every outer fold too;
//   - the authors' 98 experiments (skipped without ../shared): the held-out figures of the whole
//     procedure per architecture, beside the authors' calibrated model on the same rows.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cdpr/host/identification/cross_validation.hpp"
#include "cdpr/host/identification/identification.hpp"
#include "cdpr/host/identification/nested_cross_validation.hpp"
#include "calibrated_robot.hpp"
#include "synthetic_experiments.hpp"
#include "test_support.hpp"

namespace cdpr::host {
namespace {

using json = nlohmann::json;

std::vector<ExperimentRow> rows_of(const std::string& text, const Robot& robot) {
  Result<std::vector<ExperimentRow>> parsed = parse_experiments(text, robot);
  EXPECT_TRUE(parsed) << parsed.error().message;
  return parsed ? *parsed : std::vector<ExperimentRow>{};
}

Robot com_off(const Robot& nominal) {
  Robot t = nominal;
  t.com += Vec3<double>(0.006, -0.004, 0.012);
  return t;
}

IdentSettings synthetic_settings() {
  IdentSettings s;
  s.sigma_f = 0.005;
  return s;
}

SelectionSettings synthetic_selection() {
  SelectionSettings sel;
  sel.pool = {Tier::kCom, Tier::kInertia, Tier::kGravity, Tier::kOffsets};
  sel.prior_scales = {1.0, 4.0};
  sel.inner_folds = 3;
  return sel;
}

TEST(NestedCrossValidation, TheFitNeverSeesTheRowsItsFoldHoldsOut) {
  const Robot robot = test::load_robot("unibo-4cable");
  std::vector<ExperimentRow> rows = rows_of(test::synthetic_experiments(robot, 4, 0.0, 5), robot);
  ASSERT_GE(rows.size(), 10u);
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r].exp = static_cast<int>(r);  // a marker: the position
  const int folds = 4;
  const unsigned seed = 3;
  const std::vector<int> fold_of = assign_folds(static_cast<int>(rows.size()), folds, seed);
  int calls = 0;
  Result<CrossValidation> cv = cross_validate_with(
      robot, rows, folds, seed,
      [&](int f, const std::vector<ExperimentRow>& train, const std::vector<int>& index, FoldModel& model) {
        ++calls;
        EXPECT_EQ(train.size(), index.size());
        for (std::size_t k = 0; k < train.size(); ++k) {
          EXPECT_NE(fold_of[train[k].exp], f) << "row " << train[k].exp << " is held out by fold " << f;
          EXPECT_EQ(train[k].exp, index[k]);
        }
        EXPECT_EQ(static_cast<int>(train.size()) + std::count(fold_of.begin(), fold_of.end(), f),
                  static_cast<long>(rows.size()));
        model.robot = robot;
        return Error::ok();
      });
  ASSERT_TRUE(cv) << cv.error().message;
  EXPECT_EQ(calls, folds);
  EXPECT_EQ(cv->fold_of, fold_of);
  // Every fold is used, sizes within one.
  for (int f = 0; f < folds; ++f) {
    const long c = std::count(fold_of.begin(), fold_of.end(), f);
    EXPECT_GE(c, static_cast<long>(rows.size()) / folds);
    EXPECT_LE(c, static_cast<long>(rows.size()) / folds + 1);
  }
}

// Rows from a robot whose centre of mass alone is 1.5 cm off the file's: the selection fits the com,
// and holds inertia, gravity and the offsets at the file's values; nested, every outer fold makes the
// same choice on its own training rows, and the held-out error falls below the file's. An outer fold's
// held-out rows corrupted change neither that fold's selection nor its fitted model.
TEST(NestedCrossValidation, RowsFromAComOffRobotSelectTheComAlone) {
  const Robot nominal = test::load_robot("unibo-4cable");
  const std::vector<ExperimentRow> rows =
      rows_of(test::synthetic_experiments(com_off(nominal), 12, 0.005, 41), nominal);
  ASSERT_GE(rows.size(), 20u);
  const IdentSettings s = synthetic_settings();
  const SelectionSettings sel = synthetic_selection();

  Result<ModelSelection> m = select_model(nominal, rows, s, sel, 7);
  ASSERT_TRUE(m) << m.error().message;
  for (const CandidateScore& c : m->tried)
    std::printf("  tried %-28s prior x%-4g inner mean %.3f %% max %.3f %% score %.3f\n", tiers_label(c.tiers).c_str(),
                c.prior_scale, c.mean, c.max, c.score);
  std::printf("selected on all %zu rows: %s, prior scale %g\n", rows.size(), tiers_label(m->tiers).c_str(),
              m->prior_scale);
  ASSERT_EQ(m->tiers, std::vector<Tier>{Tier::kCom});
  // Fitted with the choice: what was not selected is the file's, exactly.
  IdentSettings chosen = s;
  chosen.tiers = m->tiers;
  chosen.prior_scale = m->prior_scale;
  IdentResult fit;
  const Error e = identify(nominal, rows, chosen, fit);
  ASSERT_TRUE(e.is_ok()) << e.what();
  EXPECT_EQ(fit.robot.inertia_com, nominal.inertia_com);
  EXPECT_EQ(fit.robot.gravity, nominal.gravity);
  for (double d : fit.offsets) EXPECT_EQ(d, 0.0);
  EXPECT_LT((fit.robot.com - com_off(nominal).com).norm(), 0.25 * (nominal.com - com_off(nominal).com).norm());

  const int outer = 3;
  const unsigned seed = 11;
  Result<NestedCrossValidation> n = nested_cross_validate(nominal, rows, s, sel, outer, seed);
  ASSERT_TRUE(n) << n.error().message;
  ASSERT_EQ(n->folds.size(), static_cast<std::size_t>(outer));
  for (const OuterFold& f : n->folds) {
    std::printf("outer fold %d: %zu inner rows, %zu held out: chose %s at prior scale %g\n", f.fold + 1,
                f.inner_rows.size(), f.held_out.size(), tiers_label(f.selection.tiers).c_str(),
                f.selection.prior_scale);
    EXPECT_EQ(f.selection.tiers, std::vector<Tier>{Tier::kCom}) << "outer fold " << f.fold + 1;
    // The selection saw the outer training rows only, and all of them.
    for (int r : f.inner_rows) EXPECT_NE(n->outer.fold_of[r], f.fold) << "row " << r;
    EXPECT_EQ(f.inner_rows.size() + f.held_out.size(), rows.size());
    EXPECT_EQ(f.selection.fold_of.size(), f.inner_rows.size());
  }
  const CrossValidation& cv = n->outer;
  std::printf("nested held out: file mean %.3f %% max %.3f %%, selected and fitted mean %.3f %% max %.3f %%\n",
              cv.mean_initial, cv.max_initial, cv.mean_identified, cv.max_identified);
  EXPECT_LT(cv.mean_identified, 0.5 * cv.mean_initial);
  EXPECT_LT(cv.max_identified, cv.max_initial);

  // Fold 1's held-out rows, corrupted (+20 %): fold 1's selection and predictions do not move.
  std::vector<ExperimentRow> bad = rows;
  for (int r : n->folds[0].held_out)
    for (double& f : bad[r].f_exp) f *= 1.2;
  Result<NestedCrossValidation> nb = nested_cross_validate(nominal, bad, s, sel, outer, seed);
  ASSERT_TRUE(nb) << nb.error().message;
  const ModelSelection &a = n->folds[0].selection, &b = nb->folds[0].selection;
  EXPECT_EQ(a.tiers, b.tiers);
  EXPECT_EQ(a.prior_scale, b.prior_scale);
  ASSERT_EQ(a.tried.size(), b.tried.size());
  for (std::size_t k = 0; k < a.tried.size(); ++k) EXPECT_EQ(a.tried[k].score, b.tried[k].score) << k;
  for (int r : n->folds[0].held_out) EXPECT_EQ(n->outer.predicted[r], nb->outer.predicted[r]) << "row " << r;
}

// The same rows with the default grid of prior scales (0.01-4) and its tightest rule: still the com
// alone, and the com comes back to within 1 mm (a scale that held it near the file's value would score
// far worse than the best and is not within the rule's reach).
TEST(NestedCrossValidation, TheDefaultGridStillSelectsTheComAloneAndLetsItMove) {
  const Robot nominal = test::load_robot("unibo-4cable");
  const std::vector<ExperimentRow> rows =
      rows_of(test::synthetic_experiments(com_off(nominal), 12, 0.005, 41), nominal);
  SelectionSettings sel = synthetic_selection();
  sel.prior_scales = SelectionSettings{}.prior_scales;
  Result<ModelSelection> m = select_model(nominal, rows, synthetic_settings(), sel, 7);
  ASSERT_TRUE(m) << m.error().message;
  std::printf("default grid: %s at prior scale %g\n", tiers_label(m->tiers).c_str(), m->prior_scale);
  ASSERT_EQ(m->tiers, std::vector<Tier>{Tier::kCom});
  IdentSettings chosen = synthetic_settings();
  chosen.tiers = m->tiers;
  chosen.prior_scale = m->prior_scale;
  IdentResult fit;
  ASSERT_TRUE(identify(nominal, rows, chosen, fit).is_ok());
  std::printf("com off by %.1f mm, identified %.2f mm from the truth\n",
              1e3 * (nominal.com - com_off(nominal).com).norm(), 1e3 * (fit.robot.com - com_off(nominal).com).norm());
  // Measured 0.40 mm from the truth at scale 0.05 (its prior σ 1 mm, the offset 14 mm): the data, not
  // the tight prior, decide where the com goes.
  EXPECT_LT((fit.robot.com - com_off(nominal).com).norm(), 1e-3);
}

// The authors' 98 experiments with their calibrated robot (../shared; skipped without it): 5 outer
// folds (seed 1), 4 inner, the default pool and grid, mean+max. Per architecture the held-out mean
// and max of the whole procedure beside the authors' model on the same rows (docs/identification.md
// has the table). The bounds are the measured figures with a margin. The worst row overall must be
// no worse than the authors' model's (the 2-cable rows' own worst is not: 5.68 against 5.38 %).
TEST(NestedCrossValidation, OnTheRealExperimentsTheHeldOutFiguresPerArchitecture) {
  const std::string dir = test::shared_path("data/unibo-experiments/");
  std::ifstream cf(dir + "robot-calibrated.json"), ef(dir + "experiments.json");
  if (!cf || !ef) GTEST_SKIP() << "no " << dir << " here (configure with -DCDPR_SHARED_DIR=...)";
  const Robot robot = test::calibrated_robot(json::parse(cf));
  std::stringstream es;
  es << ef.rdbuf();
  const std::vector<ExperimentRow> rows = rows_of(es.str(), robot);
  ASSERT_EQ(rows.size(), 98u);
  Result<NestedCrossValidation> n = nested_cross_validate(robot, rows, IdentSettings{}, SelectionSettings{}, 5, 1);
  ASSERT_TRUE(n) << n.error().message;
  for (const OuterFold& f : n->folds)
    std::printf("real data, outer fold %d (%zu held out): chose %s at prior scale %g (inner score %.3f)\n", f.fold + 1,
                f.held_out.size(), tiers_label(f.selection.tiers).c_str(), f.selection.prior_scale, f.selection.score);
  const CrossValidation& cv = n->outer;
  struct Bound {
    int cables;
    double mean, max;  // the procedure's held-out figures may not exceed these
  };
  const std::vector<Bound> bounds = {
      // measured: 4 cables 2.26 % / 5.72 %, 3 cables 1.68 % / 5.52 %, 2 cables 1.64 % / 5.68 % (the
      // authors' model: 2.66 / 6.24, 1.87 / 6.10, 1.86 / 5.38); seeds 2 and 3 give the same within
      // 0.3 % (docs/identification.md)
      {4, 2.40, 6.00},
      {3, 1.80, 5.90},
      {2, 1.80, 5.90}};
  for (const ArchitectureError& a : cv.architectures) {
    std::printf(
        "real data, %d cables (%d frequencies), nested held out: authors' model mean %.2f %% max %.2f %%; "
        "selected and identified mean %.2f %% max %.2f %%\n",
        a.cables, a.measured, a.mean_initial, a.max_initial, a.mean_identified, a.max_identified);
    for (const Bound& b : bounds)
      if (b.cables == a.cables) {
        EXPECT_LE(a.mean_identified, b.mean) << a.cables << " cables";
        EXPECT_LE(a.max_identified, b.max) << a.cables << " cables";
      }
  }
  std::printf(
      "real data, all: authors' model mean %.2f %% max %.2f %%; selected and identified mean %.2f %% max %.2f %%\n",
      cv.mean_initial, cv.max_initial, cv.mean_identified, cv.max_identified);
  EXPECT_LT(cv.mean_identified, cv.mean_initial);
  // The worst held-out row of the whole procedure is no worse than the authors' model's worst.
  EXPECT_LE(cv.max_identified, cv.max_initial);
  for (const ArchitectureError& a : cv.architectures) EXPECT_LT(a.mean_identified, a.mean_initial) << a.cables;
}

}  // namespace
}  // namespace cdpr::host
