// Helpers shared by the test suites.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/host/config/robot_file.hpp"

namespace cdpr::test {

inline std::string source_path(const std::string& relative) {
  return std::string(CDPR_SOURCE_DIR) + "/" + relative;
}
inline std::string shared_path(const std::string& relative) {
  return std::string(CDPR_SHARED_DIR) + "/" + relative;
}

inline Robot load_robot(const std::string& name) {
  const auto result = host::load_robot_file(source_path("targets/robots/" + name + ".yaml"));
  EXPECT_TRUE(result) << result.error().message;
  return result ? result->robot : Robot{};
}

inline Vec6<double> pose(double x, double y, double z, double e1, double e2, double e3) {
  Vec6<double> p;
  p << x, y, z, e1, e2, e3;
  return p;
}

// The default controlled coordinates for n cables (x z | x y z | x y z e3 | x y z e2 e3).
inline CoordinateSplit controlled(int n) {
  CoordinateSplit s;
  EXPECT_EQ(default_controlled_split(n, s), Status::kOk);
  return s;
}

}  // namespace cdpr::test
