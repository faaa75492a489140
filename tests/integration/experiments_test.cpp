// The authors' 98 recorded experiments (../shared/data/unibo-experiments): with their calibrated
// parameters, equilibrium from each measured l and the modal analysis there must reproduce their own
// modelled frequencies; the distance to the measured ones is the model's accuracy (paper Table 4).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/statics/hanging_guess.hpp"
#include "calibrated_robot.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using nlohmann::json;

const std::string kDataDir = test::shared_path("data/unibo-experiments/");

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

using test::calibrated_robot;

TEST(AuthorsExperiments, ReproduceModelledFrequenciesOfAll98) {
  std::ifstream probe(kDataDir + "experiments.json");
  if (!probe) GTEST_SKIP() << "no " << kDataDir << " (the shared data folder is absent): nothing to compare";
  const json cal = read_json(kDataDir + "robot-calibrated.json");
  const json rows = read_json(kDataDir + "experiments.json")["rows"];
  ASSERT_EQ(rows.size(), 98u);

  struct Stats {
    std::vector<double> sum, max;
    std::vector<int> count;
  };
  std::map<int, Stats> table4;
  double worst_model = 0.0, worst_pose = 0.0;
  int compared = 0;
  for (const auto& row : rows) {
    const std::vector<int> ids = row["cables"].get<std::vector<int>>();
    const Robot robot = calibrated_robot(cal, ids);
    VecN<double> lengths(robot.n);
    for (int i = 0; i < robot.n; ++i) lengths[i] = row["l"][i].get<double>();
    Vec6<double> authors_pose;
    for (int k = 0; k < 6; ++k) authors_pose[k] = row["pose"][k].get<double>();
    // Start away from their answer: 2 cm and 0.05 rad off in every coordinate.
    Vec6<double> guess = authors_pose;
    guess += test::pose(0.02, -0.02, 0.02, 0.05, -0.05, 0.05);

    EquilibriumAnalysis a;
    const Status st = analyse_at_lengths(robot, lengths, guess, AnalysisOptions{}, a);
    ASSERT_EQ(st, Status::kOk) << "experiment " << row["exp"] << ": " << status_name(st);
    ASSERT_TRUE(a.modal.stable);
    ASSERT_EQ(a.modal.lambda, 6 - robot.n);
    worst_pose = std::max(worst_pose, (a.pose - authors_pose).cwiseAbs().maxCoeff());

    std::vector<double> f_model = row["f_model"].get<std::vector<double>>();
    std::vector<double> f_exp = row["f_exp"].get<std::vector<double>>();
    // Their eigen-order is not ascending: pair measured with modelled, then sort by modelled.
    std::vector<std::pair<double, double>> modes;
    for (size_t j = 0; j < f_model.size(); ++j) modes.push_back({f_model[j], f_exp[j]});
    std::sort(modes.begin(), modes.end());
    ASSERT_EQ(static_cast<int>(modes.size()), a.modal.lambda);
    Stats& s = table4[robot.n];
    s.sum.resize(modes.size());
    s.max.resize(modes.size());
    s.count.resize(modes.size());
    for (size_t j = 0; j < modes.size(); ++j) {
      const double ours = a.modal.frequencies_hz[static_cast<int>(j)];
      const double rel = std::abs(ours - modes[j].first) / modes[j].first;
      worst_model = std::max(worst_model, rel);
      EXPECT_LT(rel, 1e-8) << "experiment " << row["exp"] << " mode " << j << ": " << ours << " vs " << modes[j].first;
      if (modes[j].second > 0.0) {
        const double d = 100.0 * std::abs(modes[j].second - ours) / ours;
        s.sum[j] += d;
        s.max[j] = std::max(s.max[j], d);
        s.count[j] += 1;
      }
    }
    ++compared;
  }
  EXPECT_EQ(compared, 98);
  std::printf(
      "experiments compared: %d; worst relative difference to the authors' modelled frequencies: %.3g; "
      "worst pose difference: %.3g\n",
      compared, worst_model, worst_pose);
  std::printf("distance to the measured frequencies (as the paper's Table 4, all 98 rows, modes ascending):\n");
  for (const auto& [n, s] : table4) {
    for (size_t j = 0; j < s.sum.size(); ++j)
      std::printf("  %d cables, mode %zu: mean %.2f%%  max %.2f%%  (%d measured)\n", n, j + 1,
                  s.sum[j] / std::max(1, s.count[j]), s.max[j], s.count[j]);
  }
}

// Without any guess from the user: the hanging-pose guess from the lengths alone leads to the
// authors' equilibrium in every experiment.
TEST(AuthorsExperiments, EquilibriumFromLengthsAloneNeedsNoGuess) {
  std::ifstream probe(kDataDir + "experiments.json");
  if (!probe) GTEST_SKIP() << "no " << kDataDir << " (the shared data folder is absent)";
  const json cal = read_json(kDataDir + "robot-calibrated.json");
  const json rows = read_json(kDataDir + "experiments.json")["rows"];
  int found = 0;
  for (const auto& row : rows) {
    const Robot robot = calibrated_robot(cal, row["cables"].get<std::vector<int>>());
    VecN<double> lengths(robot.n);
    for (int i = 0; i < robot.n; ++i) lengths[i] = row["l"][i].get<double>();
    Vec6<double> authors_pose;
    for (int k = 0; k < 6; ++k) authors_pose[k] = row["pose"][k].get<double>();
    Vec6<double> guess;
    ASSERT_EQ(hanging_pose_guess(robot, lengths, guess), Status::kOk);
    EquilibriumAnalysis a;
    const Status st = analyse_at_lengths(robot, lengths, guess, AnalysisOptions{}, a);
    EXPECT_EQ(st, Status::kOk) << "experiment " << row["exp"] << ": " << status_name(st);
    if (st == Status::kOk) {
      EXPECT_LT((a.pose - authors_pose).cwiseAbs().maxCoeff(), 1e-9) << "experiment " << row["exp"];
      ++found;
    }
  }
  std::printf("equilibria found from the lengths alone: %d of %zu\n", found, rows.size());
}

}  // namespace
}  // namespace cdpr
