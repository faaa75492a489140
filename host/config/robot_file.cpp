#include "cdpr/host/config/robot_file.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "authors_robot.hpp"
#include "yaml_keys.hpp"
#include "cdpr/host/io/atomic_file.hpp"

namespace cdpr::host {
namespace {

using namespace yaml_keys;

Vec3<double> vec3(const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence() || node.size() != 3)
    throw KeyError{key, "expected a list of 3 numbers" +
                            (node.IsSequence() ? ", got " + std::to_string(node.size()) : std::string())};
  Vec3<double> v;
  for (int i = 0; i < 3; ++i) v[i] = number(node[i], key + "[" + std::to_string(i) + "]");
  return v;
}

Mat3<double> mat3(const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence() || node.size() != 3) throw KeyError{key, "expected a 3x3 matrix (a list of 3 rows)"};
  Mat3<double> m;
  for (int r = 0; r < 3; ++r) m.row(r) = vec3(node[r], key + "[" + std::to_string(r) + "]").transpose();
  return m;
}

// What a file loads with but a person should hear about (names shortened, implausible scales).
thread_local std::vector<std::string>* g_warnings = nullptr;
thread_local bool g_missing_winch = false;

void warn(const std::string& key, const std::string& what) {
  if (g_warnings) g_warnings->push_back(key + ": " + what);
}

// Names are the user's: one longer than the firmware's fixed record is kept, shortened there (on a
// UTF-8 character boundary), with a warning.
void copy_name(const std::string& name, char* out, const std::string& key) {
  if (name.empty()) throw KeyError{key, "must not be empty"};
  // Control characters (a NUL would end the firmware's record early: the fuzzer found one) are refused.
  for (const char ch : name)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
      throw KeyError{key, "must be printable text (it holds a control character)"};
  size_t length = name.size();
  if (length >= static_cast<size_t>(kNameCapacity)) {
    length = kNameCapacity - 1;
    // Back to the start of a UTF-8 character: at most 3 continuation bytes (a run of stray ones, not
    // UTF-8, is cut where it is: the fuzzer found a name that this walked back to nothing).
    for (int back = 0; back < 3 && length > 1 && (static_cast<unsigned char>(name[length]) & 0xC0) == 0x80; ++back)
      --length;
    warn(key, "longer than " + std::to_string(kNameCapacity - 1) + " characters: shortened to '" +
                  name.substr(0, length) + "' in the controller's records");
  }
  std::memset(out, 0, kNameCapacity);
  std::memcpy(out, name.data(), length);
}

// Unit slips load without an error and give absurd numbers (a robot in millimetres: cable lengths of
// 1600 m): warn, do not refuse, on scales no cable robot of this kind has.
void plausibility(const Robot& r) {
  char b[200];
  if (r.mass > 500.0 || r.mass < 0.01) {
    std::snprintf(b, sizeof b, "%.4g kg is implausible for a cable-suspended platform (grams or tonnes?)", r.mass);
    warn("platform.mass", b);
  }
  for (int i = 0; i < r.n; ++i) {
    const Cable& c = r.cables[i];
    const std::string key = "cables[" + std::to_string(i) + "]";
    if (c.d.norm() > 100.0) {
      std::snprintf(b, sizeof b, "%.4g m from the origin: is the file in millimetres?", c.d.norm());
      warn(key + ".pulley.d", b);
    }
    if (c.attachment.norm() > 5.0) {
      std::snprintf(b, sizeof b, "%.4g m from P: is the file in millimetres?", c.attachment.norm());
      warn(key + ".attachment", b);
    }
    if (c.radius > 0.5) {
      std::snprintf(b, sizeof b, "a pulley radius of %.4g m (millimetres?)", c.radius);
      warn(key + ".pulley.radius", b);
    }
  }
  const double g = r.gravity.norm();
  if (g < 9.7 || g > 9.9) {
    std::snprintf(b, sizeof b, "|g| = %.4g m/s^2, not the Earth's 9.81", g);
    warn("gravity", b);
  }
}

std::string scalar_string(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) throw KeyError{key, "expected a string"};
  return node.Scalar();
}

// The cable's own numbers (issue 37): `mass_per_length` (kg/m) and `ea` (N), in the robot's `cable`
// section (every cable's default) or in a cable's entry (overriding it); validate_robot bounds them.
void cable_material(const YAML::Node& node, const std::string& prefix, Cable& c) {
  if (node["mass_per_length"]) c.mass_per_length = number(node["mass_per_length"], join(prefix, "mass_per_length"));
  if (node["ea"]) c.ea = number(node["ea"], join(prefix, "ea"));
}

Cable parse_cable(const YAML::Node& node, const std::string& prefix, const Cable& material) {
  require_map(node, prefix);
  check_keys(node, prefix, {"name", "pulley", "attachment", "winch", "mass_per_length", "ea"});
  Cable c;
  c.mass_per_length = material.mass_per_length;
  c.ea = material.ea;
  cable_material(node, prefix, c);
  copy_name(scalar_string(required(node, prefix, "name"), join(prefix, "name")), c.name, join(prefix, "name"));
  const std::string pp = join(prefix, "pulley");
  const YAML::Node pulley = required(node, prefix, "pulley");
  require_map(pulley, pp);
  check_keys(pulley, pp, {"d", "radius", "x", "y", "z"});
  c.d = vec3(required(pulley, pp, "d"), join(pp, "d"));
  c.radius = number(required(pulley, pp, "radius"), join(pp, "radius"));
  c.x = vec3(required(pulley, pp, "x"), join(pp, "x"));
  c.y = vec3(required(pulley, pp, "y"), join(pp, "y"));
  c.z = vec3(required(pulley, pp, "z"), join(pp, "z"));
  c.attachment = vec3(required(node, prefix, "attachment"), join(prefix, "attachment"));
  const std::string wp = join(prefix, "winch");
  // Drive settings matter only to the bus: without them the model works (freq, path, plan, shaper)
  // and the programs that drive winches say what they assume or refuse (see winch_given).
  const YAML::Node winch = node["winch"];
  if (!winch) {
    g_missing_winch = true;
    return c;
  }
  require_map(winch, wp);
  check_keys(winch, wp,
             {"node_id", "drum_radius", "gear_ratio", "counts_per_rev", "sign", "length_offset", "following_error",
              "eds", "quick_stop_option", "fault_reaction"});
  c.winch.node_id = integer(required(winch, wp, "node_id"), join(wp, "node_id"));
  c.winch.drum_radius = number(required(winch, wp, "drum_radius"), join(wp, "drum_radius"));
  c.winch.gear_ratio = number(required(winch, wp, "gear_ratio"), join(wp, "gear_ratio"));
  c.winch.counts_per_rev = integer(required(winch, wp, "counts_per_rev"), join(wp, "counts_per_rev"));
  c.winch.sign = integer(required(winch, wp, "sign"), join(wp, "sign"));
  c.winch.length_offset = number(required(winch, wp, "length_offset"), join(wp, "length_offset"));
  if (winch["following_error"]) {  // left out: the window follows from the winch limits (bus::following_window)
    c.winch.following_error = number(winch["following_error"], join(wp, "following_error"));
    if (!(c.winch.following_error > 0.0))
      throw KeyError{join(wp, "following_error"),
                     "must be a positive length (m), or left out (derived from the winch "
                     "limits)"};
  }
  // The drive's own reactions (0x605A, 0x605E): only the ones the master configures a ramp for.
  if (winch["quick_stop_option"]) {
    const std::string key = join(wp, "quick_stop_option");
    c.winch.quick_stop_option = integer(winch["quick_stop_option"], key);
    const int o = c.winch.quick_stop_option;
    if (o != 0 && o != 2 && o != 6)
      throw KeyError{key, std::to_string(o) +
                              " is not supported: 6 (slow down on the quick-stop ramp, stay in quick stop active), 2 "
                              "(the same, then switch on disabled) or 0 (disable the drive at once)"};
  }
  if (winch["fault_reaction"]) {
    const std::string key = join(wp, "fault_reaction");
    c.winch.fault_reaction = integer(winch["fault_reaction"], key);
    const int o = c.winch.fault_reaction;
    if (o != 0 && o != 2)
      throw KeyError{key, std::to_string(o) +
                              " is not supported: 2 (slow down on the quick-stop ramp, then fault: disabled) or 0 "
                              "(disable the drive at once: only a brake holds the winch)"};
  }
  return c;
}

// Each winch's `eds` (the vendor's CiA 306 EDS of its drive, host/canopen checks it before bring-up),
// relative to the robot file's directory; "" where none is named.
std::vector<std::string> winch_eds(const YAML::Node& root, const std::string& origin) {
  std::vector<std::string> out;
  const std::size_t slash = origin.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : origin.substr(0, slash + 1);
  for (std::size_t i = 0; i < root["cables"].size(); ++i) {
    const YAML::Node winch = root["cables"][i]["winch"];
    const bool given = winch && winch.IsMap() && winch["eds"];
    const std::string key = "cables[" + std::to_string(i) + "].winch.eds";
    const std::string path = given ? scalar_string(winch["eds"], key) : "";
    if (given && path.empty()) throw KeyError{key, "expected the path of an EDS file"};
    out.push_back(path.empty() || path[0] == '/' ? path : dir + path);
  }
  return out;
}

// `sim: {ea: N, cable_damping: ratio, platform_damping: {linear: N s/m, angular: N m s/rad},
//       drives: {rated_torque: N m, coulomb_friction: N m, viscous_friction: N m s/rad, torque_noise: per mille}}`.
PlantSettings parse_sim(const YAML::Node& node) {
  require_map(node, "sim");
  check_keys(node, "sim", {"ea", "cable_damping", "platform_damping", "drives"});
  PlantSettings s;
  if (node["ea"]) s.ea = number(node["ea"], "sim.ea");
  if (node["cable_damping"]) s.cable_damping = number(node["cable_damping"], "sim.cable_damping");
  if (const YAML::Node d = node["platform_damping"]) {
    require_map(d, "sim.platform_damping");
    check_keys(d, "sim.platform_damping", {"linear", "angular"});
    if (d["linear"]) s.linear_damping = number(d["linear"], "sim.platform_damping.linear");
    if (d["angular"]) s.angular_damping = number(d["angular"], "sim.platform_damping.angular");
  }
  if (const YAML::Node t = node["drives"]) {
    require_map(t, "sim.drives");
    check_keys(t, "sim.drives", {"rated_torque", "coulomb_friction", "viscous_friction", "torque_noise"});
    DriveTorqueSettings& q = s.drives;
    if (t["rated_torque"]) q.rated_torque = number(t["rated_torque"], "sim.drives.rated_torque");
    if (t["coulomb_friction"]) q.coulomb_friction = number(t["coulomb_friction"], "sim.drives.coulomb_friction");
    if (t["viscous_friction"]) q.viscous_friction = number(t["viscous_friction"], "sim.drives.viscous_friction");
    if (t["torque_noise"]) q.torque_noise = number(t["torque_noise"], "sim.drives.torque_noise");
  }
  if (const Error e = check_plant_settings(s)) {  // "key: reason"
    const std::string& problem = e.message;
    const size_t colon = problem.find(':');
    throw KeyError{"sim." + problem.substr(0, colon), problem.substr(colon + 2)};
  }
  return s;
}

Robot parse_robot(const YAML::Node& root) {
  require_map(root, "");
  check_keys(root, "", {"name", "gravity", "angles", "platform", "cables", "cable", "sim"});
  Robot robot;
  copy_name(scalar_string(required(root, "", "name"), "name"), robot.name, "name");
  robot.gravity = vec3(required(root, "", "gravity"), "gravity");
  if (const YAML::Node angles = root["angles"]) {
    const std::string a = scalar_string(angles, "angles");
    if (a == "xyz")
      robot.angles = AngleConvention::kXyz;
    else if (a == "zyx")
      robot.angles = AngleConvention::kZyx;
    else
      throw KeyError{"angles", "expected 'xyz' or 'zyx', got '" + a + "'"};
  }
  const YAML::Node platform = required(root, "", "platform");
  require_map(platform, "platform");
  check_keys(platform, "platform", {"mass", "inertia_com", "com", "wrench"});
  robot.mass = number(required(platform, "platform", "mass"), "platform.mass");
  robot.inertia_com = mat3(required(platform, "platform", "inertia_com"), "platform.inertia_com");
  robot.com = vec3(required(platform, "platform", "com"), "platform.com");
  if (const YAML::Node wrench = platform["wrench"]) {
    require_map(wrench, "platform.wrench");
    check_keys(wrench, "platform.wrench", {"force", "point", "moment"});
    if (wrench["force"]) robot.wrench.force = vec3(wrench["force"], "platform.wrench.force");
    if (wrench["point"]) robot.wrench.point = vec3(wrench["point"], "platform.wrench.point");
    if (wrench["moment"]) robot.wrench.moment = vec3(wrench["moment"], "platform.wrench.moment");
  }
  const YAML::Node cables = required(root, "", "cables");
  if (!cables.IsSequence()) throw KeyError{"cables", "expected a list of cables"};
  if (cables.size() < static_cast<size_t>(kMinCables) || cables.size() > static_cast<size_t>(kMaxCables))
    throw KeyError{"cables", "an underactuated robot needs 2 to 5 cables, got " + std::to_string(cables.size())};
  robot.n = static_cast<int>(cables.size());
  Cable material;
  if (const YAML::Node m = root["cable"]) {
    require_map(m, "cable");
    check_keys(m, "cable", {"mass_per_length", "ea"});
    cable_material(m, "cable", material);
  }
  for (int i = 0; i < robot.n; ++i) {
    robot.cables[i] = parse_cable(cables[i], "cables[" + std::to_string(i) + "]", material);
    if (!cables[i]["winch"]) robot.cables[i].winch.node_id = i + 1;  // distinct, as validation wants
  }

  const RobotError e = validate_robot(robot);
  if (!e.ok()) {
    const std::string key = e.cable >= 0 ? "cables[" + std::to_string(e.cable) + "]." + e.key : std::string(e.key);
    throw KeyError{key, e.reason};
  }
  return robot;
}

}  // namespace

namespace {
// "file: key: reason" (no key when the file as a whole is at fault).
Error file_error(const std::string& file, const std::string& key, const std::string& reason) {
  return make_error(Status::kInvalidRobot, file + ": " + (key.empty() ? std::string() : key + ": ") + reason);
}
}  // namespace

Result<RobotFile> parse_robot_yaml(const std::string& text, const std::string& origin) {
  RobotFile result;
  try {
    YAML::Node root = YAML::Load(text);
    if (is_authors_robot(root)) {
      root = authors_robot_node(root);
      result.warnings.push_back(
          "read as the authors' calibrated-robot JSON (IRMA-LAB/cdpr_matlab's conversion): cables named by their "
          "id, no winch entries (the simulated drives' defaults: real drives need a robot file with winch entries)");
    }
    g_warnings = &result.warnings;
    g_missing_winch = false;
    result.robot = parse_robot(root);
    result.winch_given = !g_missing_winch;
    result.winch_eds = winch_eds(root, origin);
    plausibility(result.robot);
    if (root["sim"]) {
      result.sim = parse_sim(root["sim"]);
      result.has_sim = true;
    }
    // The plant's one EA defaults to the model's (the stiffest cable's where they differ).
    if (!(root["sim"] && root["sim"]["ea"])) {
      double ea = 0.0;
      for (int i = 0; i < result.robot.n; ++i) ea = std::max(ea, result.robot.cables[i].ea);
      if (ea > 0.0) result.sim.ea = ea;
    }
    g_warnings = nullptr;
  } catch (const KeyError& e) {
    g_warnings = nullptr;
    return file_error(origin, e.key, e.reason);
  } catch (const YAML::Exception& e) {
    g_warnings = nullptr;
    return file_error(origin, "", std::string("not valid YAML: ") + e.what());
  }
  return result;
}

Result<RobotFile> load_robot_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return file_error(path, "", "cannot be opened");
  // The size is checked before reading (kMaxRobotFileBytes; the paper's robot is 2 kB).
  Result<std::string> text = read_file_capped(path, kMaxRobotFileBytes, "robot files");
  if (!text) return make_error(Status::kInvalidRobot, text.error().message);
  return parse_robot_yaml(*text, path);
}

namespace {
std::string fmt_number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
std::string fmt_vec(const Vec3<double>& v) {
  return "[" + fmt_number(v[0]) + ", " + fmt_number(v[1]) + ", " + fmt_number(v[2]) + "]";
}
}  // namespace

// A YAML double-quoted scalar: '"' and '\\' escaped, control characters as
// \xNN, so that any name the loader accepted reads back the same (the fuzzer found a name with '"').
static std::string quoted(const char* text) {
  std::string out = "\"";
  for (const char* p = text; *p; ++p) {
    const unsigned char ch = static_cast<unsigned char>(*p);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += static_cast<char>(ch);
    } else if (ch < 0x20 || ch == 0x7f) {  // (bytes ≥ 0x80, UTF-8, pass as they are)
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", ch);
      out += buf;
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

std::string robot_to_yaml(const Robot& robot, const PlantSettings* sim) {
  std::ostringstream y;
  y << "name: " << quoted(robot.name) << "\n";
  y << "gravity: " << fmt_vec(robot.gravity) << "\n";
  y << "angles: " << (robot.angles == AngleConvention::kZyx ? "zyx" : "xyz") << "\n";
  y << "platform:\n";
  y << "  mass: " << fmt_number(robot.mass) << "\n";
  y << "  inertia_com: [" << fmt_vec(robot.inertia_com.row(0).transpose()) << ", "
    << fmt_vec(robot.inertia_com.row(1).transpose()) << ", " << fmt_vec(robot.inertia_com.row(2).transpose()) << "]\n";
  y << "  com: " << fmt_vec(robot.com) << "\n";
  y << "  wrench: {force: " << fmt_vec(robot.wrench.force) << ", point: " << fmt_vec(robot.wrench.point)
    << ", moment: " << fmt_vec(robot.wrench.moment) << "}\n";
  y << "cables:\n";
  for (int i = 0; i < robot.n; ++i) {
    const Cable& c = robot.cables[i];
    y << "  - name: " << quoted(c.name) << "\n";
    y << "    pulley: {d: " << fmt_vec(c.d) << ", radius: " << fmt_number(c.radius) << ", x: " << fmt_vec(c.x)
      << ", y: " << fmt_vec(c.y) << ", z: " << fmt_vec(c.z) << "}\n";
    y << "    attachment: " << fmt_vec(c.attachment) << "\n";
    if (c.mass_per_length != 0.0) y << "    mass_per_length: " << fmt_number(c.mass_per_length) << "\n";
    if (c.ea != 0.0) y << "    ea: " << fmt_number(c.ea) << "\n";
    y << "    winch: {node_id: " << c.winch.node_id << ", drum_radius: " << fmt_number(c.winch.drum_radius)
      << ", gear_ratio: " << fmt_number(c.winch.gear_ratio) << ", counts_per_rev: " << c.winch.counts_per_rev
      << ", sign: " << c.winch.sign << ", length_offset: " << fmt_number(c.winch.length_offset)
      << (c.winch.following_error > 0.0 ? ", following_error: " + fmt_number(c.winch.following_error) : "")
      << ", quick_stop_option: " << c.winch.quick_stop_option << ", fault_reaction: " << c.winch.fault_reaction
      << "}\n";
  }
  if (sim)
    y << "sim: {ea: " << fmt_number(sim->ea) << ", cable_damping: " << fmt_number(sim->cable_damping)
      << ", platform_damping: {linear: " << fmt_number(sim->linear_damping)
      << ", angular: " << fmt_number(sim->angular_damping) << "}";
  if (sim && !(sim->drives == DriveTorqueSettings{}))
    y << ", drives: {rated_torque: " << fmt_number(sim->drives.rated_torque)
      << ", coulomb_friction: " << fmt_number(sim->drives.coulomb_friction)
      << ", viscous_friction: " << fmt_number(sim->drives.viscous_friction)
      << ", torque_noise: " << fmt_number(sim->drives.torque_noise) << "}";
  if (sim) y << "}\n";
  return y.str();
}

}  // namespace cdpr::host
