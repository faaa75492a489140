// The authors' calibrated prototype (../shared/data/unibo-experiments/robot-calibrated.json) as a
// robot, with the given cables (1-based ids; all four by default), written as a robot file and read
// back so that it passes the loader's checks. The data is read where it lies, never copied in.
#pragma once

#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cdpr/model/robot.hpp"
#include "cdpr/host/config/robot_file.hpp"

namespace cdpr::test {

inline Vec3<double> json_v3(const nlohmann::json& j) {
  return Vec3<double>(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

inline Robot calibrated_robot(const nlohmann::json& cal, const std::vector<int>& ids = {1, 2, 3, 4}) {
  Robot r;
  std::snprintf(r.name, kNameCapacity, "calibrated-%zucable", ids.size());
  r.n = static_cast<int>(ids.size());
  r.mass = cal["mass"].get<double>();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) r.inertia_com(i, k) = cal["inertia_G_local"][i][k].get<double>();
  r.com = json_v3(cal["com_local"]);
  r.gravity = cal["g"].get<double>() * json_v3(cal["gravity_dir"]);
  for (int i = 0; i < r.n; ++i) {
    const nlohmann::json* c = nullptr;
    for (const auto& cj : cal["cables"])
      if (cj["id"].get<int>() == ids[i]) c = &cj;
    Cable& cable = r.cables[i];
    std::snprintf(cable.name, kNameCapacity, "%d", ids[i]);
    cable.d = json_v3((*c)["d"]);
    cable.radius = (*c)["r"].get<double>();
    cable.x = json_v3((*c)["x"]);
    cable.y = json_v3((*c)["y"]);
    cable.z = json_v3((*c)["z"]);
    cable.attachment = json_v3((*c)["a_local"]);
    cable.winch.node_id = ids[i];
  }
  const auto parsed = host::parse_robot_yaml(host::robot_to_yaml(r), "<calibrated>");
  EXPECT_TRUE(parsed) << parsed.error().message;
  return parsed ? parsed->robot : Robot{};
}

}  // namespace cdpr::test
