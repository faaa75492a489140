#include "cdpr/host/auth/operators.hpp"

#include <yaml-cpp/yaml.h>

#include "cdpr/host/io/bounded_file.hpp"

namespace cdpr::host::auth {

namespace {

struct Named {
  const char* name;
  unsigned bit;
};
constexpr Named kPermissions[] = {
    {"move", kMayMove}, {"reset", kMayReset}, {"shutdown", kMayShutdown}, {"enable", kMayEnable}};

Error bad(const std::string& path, const std::string& why) {
  return make_error(Status::kInvalidArgument, path + " (the operators file): " + why);
}

}  // namespace

unsigned permission_for(std::int8_t command) {
  switch (command) {
    case cdpr::command_t::MOVE:
      return kMayMove;
    case cdpr::command_t::RESET:
      return kMayReset;
    case cdpr::command_t::SHUTDOWN:
      return kMayShutdown;
    case cdpr::command_t::ENABLE:
      return kMayEnable;
    default:  // STOP, QUICK_STOP: always
      return 0;
  }
}

const char* permission_name(unsigned permission) {
  for (const Named& p : kPermissions)
    if (p.bit == permission) return p.name;
  return "stop";
}

std::string permissions_text(unsigned may) {
  std::string out;
  for (const Named& p : kPermissions)
    if (may & p.bit) out += std::string(out.empty() ? "" : ", ") + p.name;
  return out.empty() ? "stop only" : out + ", stop";
}

Result<std::vector<Key>> load_operators(const std::string& path) {
  FileRules rules = FileRules::secret(64 << 10);
  rules.max_mode = 0644;  // not a secret, but nobody else may change who commands the robot
  auto text = read_bounded_file(path, rules, "the operators file");
  if (!text) return text.error();
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  YAML::Node doc;
  try {
    doc = YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    return bad(path, std::string("not YAML: ") + e.what());
  }
  if (!doc.IsSequence()) return bad(path, "a list of {key: FILE, may: [...]} entries is expected");
  std::vector<Key> keys;
  for (std::size_t i = 0; i < doc.size(); ++i) {
    const YAML::Node e = doc[i];
    const std::string where = "entry " + std::to_string(i + 1);
    if (!e.IsMap() || !e["key"] || !e["key"].IsScalar()) return bad(path, where + ": no key: FILE");
    for (const auto& kv : e) {
      const std::string k = kv.first.as<std::string>();
      if (k != "key" && k != "may") return bad(path, where + ": unknown key '" + k + "' (key, may)");
    }
    std::string file = e["key"].as<std::string>();
    if (!file.empty() && file[0] != '/') file = dir + file;
    auto key = load_key(file);
    if (!key) return bad(path, where + ": " + key.error().message);
    key->may = 0;
    if (e["may"]) {
      if (!e["may"].IsSequence()) return bad(path, where + ": may: a list (move, reset, shutdown, enable)");
      for (const auto& p : e["may"]) {
        const std::string name = p.as<std::string>();
        unsigned bit = name == "stop" ? 0u : ~0u;
        for (const Named& n : kPermissions)
          if (name == n.name) bit = n.bit;
        if (bit == ~0u)
          return bad(path, where + ": may: unknown permission '" + name + "' (move, reset, shutdown, enable, stop)");
        key->may |= bit;
      }
    }
    for (const Key& k : keys)
      if (k.id == key->id) return bad(path, where + ": the same key as " + k.name);
    keys.push_back(*key);
  }
  if (static_cast<int>(keys.size()) > kMaxKeys)
    return bad(path, std::to_string(keys.size()) + " keys: at most " + std::to_string(kMaxKeys));
  return keys;
}

}  // namespace cdpr::host::auth
