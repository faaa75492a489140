// The authors' calibrated prototype (../shared/data/unibo-experiments/robot-calibrated.json) as a
// robot, with the given cables (1-based ids; all four by default), written as a robot file and read
// back so that it passes the loader's checks. The data is read where it lies, never copied in.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cdpr/model/robot.hpp"
#include "cdpr/host/config/robot_file.hpp"

namespace cdpr::test {

// Read by the robot file loader itself (it takes the authors' format), then the cables `ids` kept in
// that order with their node ids (the cable's id).
inline Robot calibrated_robot(const nlohmann::json& cal, const std::vector<int>& ids = {1, 2, 3, 4}) {
  const auto all = host::parse_robot_yaml(cal.dump(), "<calibrated>");
  EXPECT_TRUE(all) << all.error().message;
  if (!all) return Robot{};
  Robot r = all->robot;
  std::snprintf(r.name, kNameCapacity, "calibrated-%zucable", ids.size());
  r.n = static_cast<int>(ids.size());
  for (int i = 0; i < r.n; ++i) {
    int found = -1;
    for (int k = 0; k < all->robot.n; ++k)
      if (std::to_string(ids[i]) == all->robot.cables[k].name) found = k;
    EXPECT_GE(found, 0) << "no cable " << ids[i];
    if (found < 0) return Robot{};
    r.cables[i] = all->robot.cables[found];
    r.cables[i].winch.node_id = ids[i];
  }
  const auto parsed = host::parse_robot_yaml(host::robot_to_yaml(r), "<calibrated>");
  EXPECT_TRUE(parsed) << parsed.error().message;
  return parsed ? parsed->robot : Robot{};
}

}  // namespace cdpr::test
