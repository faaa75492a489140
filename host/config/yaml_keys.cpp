#include "yaml_keys.hpp"

#include <algorithm>
#include <utility>
#include <vector>

namespace cdpr::host::yaml_keys {

// Thrown by the robot-file readers, turned into an Error at parse_robot_yaml.
std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

void require_map(const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) throw KeyError{key, "expected a mapping"};
}

// Edit distance (insertions, deletions, substitutions), for the nearest known key of a misspelt one.
namespace {
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}
}  // namespace

// Unknown keys and keys given twice are refused. A map's lookup by key finds one of two equal keys
// (yaml-cpp the first, PyYAML the last: `mass: 8` then `mass: 800` means what the reader decides), so
// duplicates are found by iterating the pairs, which yaml-cpp keeps both of.
void check_keys(const YAML::Node& node, const std::string& prefix, std::initializer_list<const char*> allowed) {
  std::vector<std::pair<std::string, int>> seen;  // key, 1-based line
  for (const auto& item : node) {
    const std::string k = item.first.as<std::string>();
    bool known = false;
    const char* nearest = nullptr;
    size_t best = 3;  // suggest only within two edits
    for (const char* a : allowed) {
      known = known || k == a;
      const size_t d = edit_distance(k, a);
      if (d < best) best = d, nearest = a;
    }
    if (!known)
      throw KeyError{join(prefix, k),
                     nearest ? "unknown key (did you mean '" + std::string(nearest) + "'?)" : "unknown key"};
    const int line = item.first.Mark().line + 1;
    for (const auto& [key, first] : seen)
      if (key == k)
        throw KeyError{join(prefix, k), "given twice (lines " + std::to_string(first) + " and " + std::to_string(line) +
                                            "): keep one (readers disagree on which counts)"};
    seen.emplace_back(k, line);
  }
}

YAML::Node required(const YAML::Node& node, const std::string& prefix, const char* key) {
  const YAML::Node child = node[key];
  if (!child) throw KeyError{join(prefix, key), "missing"};
  return child;
}

namespace {
// A scalar as T, or the key refused naming what it should have been ("a number", "an integer").
template <class T>
T scalar_as(const YAML::Node& node, const std::string& key, const char* what) {
  if (!node.IsScalar()) throw KeyError{key, std::string("expected ") + what};
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw KeyError{key, std::string("expected ") + what + ", got '" + node.Scalar() + "'"};
  }
}
}  // namespace

double number(const YAML::Node& node, const std::string& key) {
  return scalar_as<double>(node, key, "a number");
}

int integer(const YAML::Node& node, const std::string& key) {
  return scalar_as<int>(node, key, "an integer");
}

}  // namespace cdpr::host::yaml_keys
