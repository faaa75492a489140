// The key checks of the robot-file readers (robot_file.cpp, authors_robot.cpp): a refusal names the
// key and the reason (KeyError, turned into an Error at parse_robot_yaml). Private to host/config.
#pragma once

#include <initializer_list>
#include <string>

#include <yaml-cpp/yaml.h>

namespace cdpr::host::yaml_keys {

struct KeyError {
  std::string key;
  std::string reason;
};

std::string join(const std::string& prefix, const std::string& key);
void require_map(const YAML::Node& node, const std::string& key);
// Unknown keys (with the nearest known one) and keys given twice are refused.
void check_keys(const YAML::Node& node, const std::string& prefix, std::initializer_list<const char*> allowed);
YAML::Node required(const YAML::Node& node, const std::string& prefix, const char* key);
double number(const YAML::Node& node, const std::string& key);
int integer(const YAML::Node& node, const std::string& key);

}  // namespace cdpr::host::yaml_keys
