#include "authors_robot.hpp"

#include <initializer_list>

namespace cdpr::host {
namespace {

bool known(const YAML::Node& node, const std::string& prefix, std::initializer_list<const char*> keys,
           AuthorsRobotError& error) {
  for (const auto& item : node) {
    const std::string k = item.first.as<std::string>();
    bool found = false;
    for (const char* key : keys) found = found || k == key;
    if (!found) {
      error = {prefix + k, "unknown key of the authors' robot format"};
      return false;
    }
  }
  return true;
}

// Copies a value only where the authors' file has it: the robot file's parser then names what is missing.
void copy(YAML::Node to, const YAML::Node& from) {
  if (from) to = from;
}

bool convert(const YAML::Node& authors, YAML::Node& ours, AuthorsRobotError& error);

}  // namespace

bool is_authors_robot(const YAML::Node& root) {
  return root.IsMap() && root["inertia_G_local"] && root["com_local"] && root["cables"];
}

bool authors_robot_node(const YAML::Node& authors, YAML::Node& ours, AuthorsRobotError& error) {
  try {
    return convert(authors, ours, error);
  } catch (const YAML::Exception& e) {
    error = {"", std::string("the authors' robot format: a value of the wrong kind (") + e.what() + ")"};
    return false;
  }
}

namespace {
bool convert(const YAML::Node& authors, YAML::Node& ours, AuthorsRobotError& error) {
  if (!known(authors, "",
             {"name", "g", "gravity_dir", "mass", "inertia_G_local", "com_local", "rotation", "pulley_convention",
              "cables", "_doc"},
             error))
    return false;
  const YAML::Node convention = authors["pulley_convention"];
  if (convention &&
      (!convention.IsMap() || !convention["swivel_axis"] || convention["swivel_axis"].as<std::string>() != "z" ||
       !convention["entry_sign"] || convention["entry_sign"].as<std::string>() != "1")) {
    error = {"pulley_convention", "only {swivel_axis: z, entry_sign: 1} (the paper's Table 1) is read"};
    return false;
  }
  const std::string rotation = authors["rotation"] ? authors["rotation"].as<std::string>() : "RxRyRz";
  if (rotation != "RxRyRz" && rotation != "RzRyRx") {
    error = {"rotation", "RxRyRz (xyz) or RzRyRx (zyx)"};
    return false;
  }
  const YAML::Node dir = authors["gravity_dir"];
  if (!authors["g"] || !authors["g"].IsScalar() || !dir || !dir.IsSequence() || dir.size() != 3) {
    error = {"gravity_dir", "g (a number) and gravity_dir (3 numbers) are both needed"};
    return false;
  }
  const double g = authors["g"].as<double>();
  YAML::Node gravity(YAML::NodeType::Sequence);
  for (int k = 0; k < 3; ++k) gravity.push_back(g * dir[k].as<double>());
  ours = YAML::Node(YAML::NodeType::Map);
  ours["name"] = authors["name"] ? authors["name"].as<std::string>() : std::string("authors-robot");
  ours["gravity"] = gravity;
  ours["angles"] = rotation == "RxRyRz" ? "xyz" : "zyx";
  copy(ours["platform"]["mass"], authors["mass"]);
  copy(ours["platform"]["inertia_com"], authors["inertia_G_local"]);
  copy(ours["platform"]["com"], authors["com_local"]);
  const YAML::Node cables = authors["cables"];
  if (!cables.IsSequence()) {
    error = {"cables", "expected a list"};
    return false;
  }
  for (std::size_t i = 0; i < cables.size(); ++i) {
    const YAML::Node c = cables[i];
    const std::string at = "cables[" + std::to_string(i) + "].";
    if (!c.IsMap() || !known(c, at, {"id", "d", "r", "a_local", "x", "y", "z"}, error)) {
      if (!c.IsMap()) error = {at.substr(0, at.size() - 1), "expected a mapping"};
      return false;
    }
    if (!c["id"]) {
      error = {at + "id", "missing"};
      return false;
    }
    YAML::Node cable(YAML::NodeType::Map);
    cable["name"] = c["id"].as<std::string>();
    copy(cable["pulley"]["d"], c["d"]);
    copy(cable["pulley"]["radius"], c["r"]);
    copy(cable["pulley"]["x"], c["x"]);
    copy(cable["pulley"]["y"], c["y"]);
    copy(cable["pulley"]["z"], c["z"]);
    copy(cable["attachment"], c["a_local"]);
    ours["cables"].push_back(cable);
  }
  return true;
}
}  // namespace

}  // namespace cdpr::host
