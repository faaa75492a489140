// Experiments made from a known robot, for the identification suites: rows at random equilibria of
// `truth` (the unibo cable subsets 1-4, 1-3, 1+3), f_exp = the truth's frequencies + Gaussian noise,
// in the format of ../shared/data/unibo-experiments/experiments.json.
#pragma once

#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr::test {

inline const std::vector<std::vector<int>> kSubsets = {{0, 1, 2, 3}, {0, 1, 2}, {0, 2}};

inline std::string synthetic_experiments(const Robot& truth, int per_subset, double sigma_f, unsigned seed) {
  using json = nlohmann::json;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  json rows = json::array();
  for (const auto& ids : kSubsets) {
    Robot sub;
    EXPECT_EQ(select_cables(truth, ids.data(), static_cast<int>(ids.size()), sub), Status::kOk);
    CoordinateSplit split;
    default_controlled_split(sub.n, split);
    int made = 0;
    for (int tries = 0; made < per_subset && tries < 50 * per_subset; ++tries) {
      Vec6<double> target;
      target << 0.6 + 1.2 * u(rng), -0.8 + 1.2 * u(rng), -0.8 + 0.6 * u(rng), 0, 0, 0.15 * (u(rng) - 0.5);
      EquilibriumAnalysis a;
      if (analyse_at_controlled(sub, split, target, AnalysisOptions{}, a) != Status::kOk || !a.modal.stable) continue;
      if (a.tensions.minCoeff() < 8.0) continue;  // taut for the nominal robot too
      json row;
      row["exp"] = static_cast<int>(rows.size()) + 1;
      json cables = json::array(), l = json::array(), f = json::array();
      for (int id : ids) cables.push_back(truth.cables[id].name);
      for (int i = 0; i < sub.n; ++i) l.push_back(a.lengths[i]);
      for (int j = 0; j < a.modal.lambda; ++j) f.push_back(a.modal.frequencies_hz[j] + sigma_f * g(rng));
      row["cables"] = cables;
      row["l"] = l;
      row["f_exp"] = f;
      rows.push_back(row);
      ++made;
    }
  }
  return json{{"rows", rows}}.dump();
}

}  // namespace cdpr::test
