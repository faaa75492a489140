// Rewriting the changed numbers of a robot file in place (issue 20: `cdpr ident --out` onto its own
// --robot keeps the file's comments).
#include <algorithm>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "cdpr/host/config/robot_file.hpp"

namespace cdpr::host {
namespace {

struct Edit {
  std::size_t pos = 0, length = 0;
  std::string text;
};

// The node of `file` at the path of (before, after), two documents of one shape (robot_to_yaml's).
// Keys are looked up by name, sequence items by index: the file's own layout (flow or block) does not matter.
Error collect(const YAML::Node& before, const YAML::Node& after, const YAML::Node& file, const std::string& text,
              const std::string& key, std::vector<Edit>& edits) {
  if (after.IsScalar()) {
    if (before.IsScalar() && before.Scalar() == after.Scalar()) return Error::ok();
    if (!file || !file.IsScalar())
      return make_error(Status::kInvalidRobot, key + " changed but the file does not give it");
    const YAML::Mark m = file.Mark();
    const std::string& was = file.Scalar();
    if (m.pos < 0 || text.compare(static_cast<std::size_t>(m.pos), was.size(), was) != 0)
      return make_error(Status::kInvalidRobot, key + " is not written as a plain number");
    edits.push_back({static_cast<std::size_t>(m.pos), was.size(), after.Scalar()});
    return Error::ok();
  }
  if (after.IsSequence()) {
    for (std::size_t i = 0; i < after.size(); ++i) {
      const YAML::Node f = file && file.IsSequence() && i < file.size() ? file[i] : YAML::Node();
      if (Error e = collect(before[i], after[i], f, text, key + "[" + std::to_string(i) + "]", edits)) return e;
    }
    return Error::ok();
  }
  if (after.IsMap()) {
    for (const auto& item : after) {
      const std::string k = item.first.Scalar();
      const YAML::Node f = file && file.IsMap() ? file[k] : YAML::Node();
      if (Error e = collect(before[k], item.second, f, text, key.empty() ? k : key + "." + k, edits)) return e;
    }
  }
  return Error::ok();
}

}  // namespace

Result<std::string> update_robot_yaml(const std::string& original_text, const RobotFile& original,
                                      const Robot& updated) {
  const PlantSettings* sim = original.has_sim ? &original.sim : nullptr;
  std::vector<Edit> edits;
  try {
    const YAML::Node file = YAML::Load(original_text);
    const YAML::Node before = YAML::Load(robot_to_yaml(original.robot, sim));
    const YAML::Node after = YAML::Load(robot_to_yaml(updated, sim));
    if (Error e = collect(before, after, file, original_text, "", edits)) return e;
  } catch (const YAML::Exception& e) {
    return make_error(Status::kInvalidRobot, std::string("not valid YAML: ") + e.what());
  }
  std::sort(edits.begin(), edits.end(), [](const Edit& a, const Edit& b) { return a.pos > b.pos; });
  std::string text = original_text;
  for (const Edit& e : edits) text.replace(e.pos, e.length, e.text);
  // The edited file must load as the updated robot, or it is not written.
  const Result<RobotFile> check = parse_robot_yaml(text, "the edited file");
  if (!check) return make_error(Status::kInvalidRobot, check.error().message);
  if (robot_to_yaml(check->robot, sim) != robot_to_yaml(updated, sim))
    return make_error(Status::kInvalidRobot, "the edited file does not load as the identified robot");
  return text;
}

}  // namespace cdpr::host
