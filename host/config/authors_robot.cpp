#include "authors_robot.hpp"

#include <string>

#include "yaml_keys.hpp"

namespace cdpr::host {

using namespace yaml_keys;

namespace {
// Copies a value only where the authors' file has it: the robot file's parser then names what is missing.
void copy(YAML::Node to, const YAML::Node& from) {
  if (from) to = from;
}

std::string scalar(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) throw KeyError{key, "expected a scalar"};
  return node.Scalar();
}
}  // namespace

bool is_authors_robot(const YAML::Node& root) {
  return root.IsMap() && root["inertia_G_local"] && root["com_local"] && root["cables"];
}

YAML::Node authors_robot_node(const YAML::Node& authors) {
  check_keys(authors, "",
             {"name", "g", "gravity_dir", "mass", "inertia_G_local", "com_local", "rotation", "pulley_convention",
              "cables", "_doc"});
  if (const YAML::Node convention = authors["pulley_convention"]) {
    if (!convention.IsMap() || !convention["swivel_axis"] ||
        scalar(convention["swivel_axis"], "pulley_convention") != "z" || !convention["entry_sign"] ||
        scalar(convention["entry_sign"], "pulley_convention") != "1")
      throw KeyError{"pulley_convention", "only {swivel_axis: z, entry_sign: 1} (the paper's Table 1) is read"};
  }
  const std::string rotation = authors["rotation"] ? scalar(authors["rotation"], "rotation") : "RxRyRz";
  if (rotation != "RxRyRz" && rotation != "RzRyRx") throw KeyError{"rotation", "RxRyRz (xyz) or RzRyRx (zyx)"};
  const YAML::Node dir = authors["gravity_dir"];
  if (!authors["g"] || !dir || !dir.IsSequence() || dir.size() != 3)
    throw KeyError{"gravity_dir", "g (a number) and gravity_dir (3 numbers) are both needed"};
  const double g = number(authors["g"], "g");
  YAML::Node gravity(YAML::NodeType::Sequence);
  for (int k = 0; k < 3; ++k) gravity.push_back(g * number(dir[k], "gravity_dir"));
  YAML::Node ours(YAML::NodeType::Map);
  ours["name"] = authors["name"] ? scalar(authors["name"], "name") : std::string("authors-robot");
  ours["gravity"] = gravity;
  ours["angles"] = rotation == "RxRyRz" ? "xyz" : "zyx";
  copy(ours["platform"]["mass"], authors["mass"]);
  copy(ours["platform"]["inertia_com"], authors["inertia_G_local"]);
  copy(ours["platform"]["com"], authors["com_local"]);
  const YAML::Node cables = authors["cables"];
  if (!cables.IsSequence()) throw KeyError{"cables", "expected a list"};
  for (std::size_t i = 0; i < cables.size(); ++i) {
    const YAML::Node c = cables[i];
    const std::string at = "cables[" + std::to_string(i) + "]";
    require_map(c, at);
    check_keys(c, at, {"id", "d", "r", "a_local", "x", "y", "z"});
    YAML::Node cable(YAML::NodeType::Map);
    cable["name"] = scalar(required(c, at, "id"), join(at, "id"));
    copy(cable["pulley"]["d"], c["d"]);
    copy(cable["pulley"]["radius"], c["r"]);
    copy(cable["pulley"]["x"], c["x"]);
    copy(cable["pulley"]["y"], c["y"]);
    copy(cable["pulley"]["z"], c["z"]);
    copy(cable["attachment"], c["a_local"]);
    ours["cables"].push_back(cable);
  }
  return ours;
}

}  // namespace cdpr::host
