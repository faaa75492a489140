#include "cli_common.hpp"

#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/motion/input_shaper.hpp"
#include "cdpr/motion/planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "cdpr/host/config/robot_file.hpp"

namespace cdpr::cli {

namespace {}

int fail(const Output& out, const host::Error& error) {
  const char* status = status_name(error.status);
  if (out.json) {
    std::printf("%s\n", nlohmann::json{{"status", status}, {"error", error.message}}.dump(2).c_str());
  } else {
    std::fprintf(stderr, "error: %s (%s)\n", error.message.c_str(), status);
  }
  return 2;
}

int fail(const Output& out, const std::string& status, const std::string& error) {
  if (out.json) {
    std::printf("%s\n", nlohmann::json{{"status", status}, {"error", error}}.dump(2).c_str());
  } else {
    std::fprintf(stderr, "error: %s (%s)\n", error.c_str(), status.c_str());
  }
  return 2;
}

bool load_robot(const std::string& path, Robot& robot, std::string& error) {
  CableElasticity unused;
  return load_robot(path, robot, unused, error);
}

bool load_robot(const std::string& path, Robot& robot, CableElasticity& cables, std::string& error) {
  const host::Result<host::RobotFile> r = host::load_robot_file(path);
  if (!r) {
    error = r.error().message;
    return false;
  }
  robot = r->robot;
  cables = host::cable_elasticity(r->sim);
  for (const std::string& w : r->warnings) std::fprintf(stderr, "warning: %s: %s\n", path.c_str(), w.c_str());
  return true;
}

bool apply_cables(Robot& robot, const std::vector<std::string>& names, std::string& error) {
  if (names.empty()) return true;
  std::string have;
  for (int i = 0; i < robot.n; ++i) have += std::string(i ? ", " : "") + robot.cables[i].name;
  int idx[kMaxCables];
  if (names.size() < 2 || static_cast<int>(names.size()) > robot.n) {
    error = fmt::format("--cables: give 2 to {} of the robot's cables ({}), got {}", robot.n, have, names.size());
    return false;
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    idx[k] = -1;
    for (int i = 0; i < robot.n; ++i)
      if (names[k] == robot.cables[i].name) idx[k] = i;
    if (idx[k] < 0) {
      error = fmt::format("--cables: the robot has no cable '{}' (it has {})", names[k], have);
      return false;
    }
  }
  Robot sub;
  if (select_cables(robot, idx, static_cast<int>(names.size()), sub) != Status::kOk) {
    error = "--cables: a cable is named twice";
    return false;
  }
  std::snprintf(sub.name, kNameCapacity, "%.*s-%zuc", kNameCapacity - 5, robot.name, names.size());
  const RobotError e = validate_robot(sub);
  if (!e.ok()) {
    error = fmt::format("--cables: the robot with these cables is not valid: {}: {}", e.key, e.reason);
    return false;
  }
  robot = sub;
  return true;
}

void add_cables_option(CLI::App* cmd, std::vector<std::string>& names) {
  cmd->add_option("--cables", names, "use only these cables of the robot file (names, in this order)")
      ->expected(2, kMaxCables)
      ->type_name("NAME ..");
}

bool to_pose(const std::vector<double>& v, Vec6<double>& pose, std::string& error) {
  if (v.size() != 6) {
    error = fmt::format("a pose has 6 numbers (x y z e1 e2 e3), got {}", v.size());
    return false;
  }
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(v[k])) {
      error = fmt::format("pose coordinate {} is not finite", coordinate_name(k));
      return false;
    }
    pose[k] = v[k];
  }
  return true;
}

bool controlled_split(const Robot& robot, const std::vector<std::string>& names, CoordinateSplit& split,
                      std::string& error) {
  if (names.empty()) {
    default_controlled_split(robot.n, split);
    return true;
  }
  if (static_cast<int>(names.size()) != robot.n) {
    error = fmt::format("--controlled needs exactly n = {} coordinates for this robot, got {}", robot.n, names.size());
    return false;
  }
  int idx[kMaxCables];
  for (int k = 0; k < robot.n; ++k) {
    idx[k] = coordinate_index(names[k].c_str());
    if (idx[k] < 0) {
      error = fmt::format("unknown coordinate '{}' (use x y z e1 e2 e3 or 0..5)", names[k]);
      return false;
    }
  }
  if (make_split(robot.n, idx, split) != Status::kOk) {
    error = "--controlled names a coordinate twice";
    return false;
  }
  return true;
}

std::vector<std::string> shaper_kind_names() {
  std::vector<std::string> names;
  for (ShaperKind k : kShaperKinds) names.push_back(shaper_kind_name(k));
  return names;
}

std::vector<std::string> law_kind_names() {
  std::vector<std::string> names;
  for (LawKind k : kLawKinds) names.push_back(law_kind_name(k));
  return names;
}

std::string shaper_kind_list() {
  std::string list;
  for (const std::string& n : shaper_kind_names()) list += (list.empty() ? "" : ", ") + n;
  return list;
}

nlohmann::json to_json(const Vec6<double>& v) {
  return to_json_vector(v);
}

namespace {
// How each cable runs over its pulley at the equilibrium, so a user can check the file against the
// real robot: the swivel angle σ (eq. 1), the wrapped arc π − ψ, the exit point B, and the world
// direction the cable enters the pulley along (the pulley frame's z). A wrap beyond half the pulley
// is what a flipped z gives.
struct Wrap {
  double swivel_deg = 0.0, wrap_deg = 0.0;
  Vec3<double> exit = Vec3<double>::Zero(), enters = Vec3<double>::Zero();
};

std::vector<Wrap> wraps(const Robot& robot, const EquilibriumAnalysis& a) {
  std::vector<Wrap> out;
  PoseKinematics<double> kin;
  if (compute_pose_kinematics(robot, a.pose, kin) != Status::kOk) return out;
  for (int i = 0; i < robot.n; ++i) {
    const Cable& c = robot.cables[i];
    const CableGeometry<double>& g = kin.cables[i];
    Wrap w;
    w.swivel_deg = std::atan2(g.u.dot(c.y), g.u.dot(c.x)) * 180.0 / kPi;
    w.wrap_deg = (kPi - g.psi) * 180.0 / kPi;
    w.exit = g.b;
    w.enters = c.z;
    out.push_back(w);
  }
  return out;
}
}  // namespace

std::string slack_hint(const Robot& robot, const CoordinateSplit& split, const Vec6<double>& pose,
                       const EquilibriumAnalysis& failed) {
  (void)failed;
  std::string hint;
  double lowest_pulley = robot.cables[0].d.z();
  for (int i = 1; i < robot.n; ++i) lowest_pulley = std::min(lowest_pulley, robot.cables[i].d.z());
  if (pose[2] >= lowest_pulley)
    hint = fmt::format("z {:.3f} m is not below the lowest pulley ({:.3f} m), where a hanging platform must be",
                       pose[2], lowest_pulley);
  Vec3<double> centre = Vec3<double>::Zero();
  for (int i = 0; i < robot.n; ++i) centre += robot.cables[i].d / robot.n;
  Vec6<double> target = pose;
  target[0] = centre.x();
  target[1] = centre.y();
  auto taut = [&](double s, EquilibriumAnalysis& eq) {
    const Vec6<double> p = pose + s * (target - pose);
    return analyse_at_controlled(robot, split, p, AnalysisOptions{}, eq) == Status::kOk;
  };
  EquilibriumAnalysis eq;
  if (!taut(1.0, eq))
    return (hint.empty() ? "" : hint + "; ") +
           "no pose toward the middle of the pulleys at this height has every cable taut";
  double lo = 0.0, hi = 1.0;  // lo fails, hi holds
  for (int k = 0; k < 30; ++k) {
    const double mid = 0.5 * (lo + hi);
    EquilibriumAnalysis probe;
    if (taut(mid, probe))
      hi = mid;
    else
      lo = mid;
  }
  const Vec6<double> nearest = pose + hi * (target - pose);
  const double distance = (nearest.head<2>() - pose.head<2>()).norm();
  return (hint.empty() ? "" : hint + "; ") + fmt::format(
                                                 "the nearest pose with every cable taut toward the middle of the "
                                                 "pulleys is {:.3f} m away, at x {:.3f} y {:.3f} z {:.3f}",
                                                 distance, nearest[0], nearest[1], nearest[2]);
}

nlohmann::json analysis_json(const Robot& robot, const EquilibriumAnalysis& a) {
  nlohmann::json j;
  j["status"] = "ok";
  j["robot"] = robot.name;
  j["pose"] = to_json(a.pose);
  j["tensions"] = to_json_vector(a.tensions);
  j["lengths"] = to_json_vector(a.lengths);
  j["stable"] = a.modal.stable;
  j["frequencies_hz"] = to_json_vector(a.modal.frequencies_hz);
  nlohmann::json free = nlohmann::json::array();
  for (int k = 0; k < a.free_motion.split.free_count(); ++k)
    free.push_back(coordinate_name(a.free_motion.split.free_at(k)));
  j["free_coordinates"] = free;
  nlohmann::json modes = nlohmann::json::array();
  for (int m = 0; m < a.modal.lambda; ++m) modes.push_back(to_json_vector(a.modal.modes.col(m)));
  j["modes"] = modes;
  j["iterations"] = a.report.iterations;
  j["equilibrium_residual"] = a.report.residual;
  nlohmann::json pulleys = nlohmann::json::array();
  const std::vector<Wrap> w = wraps(robot, a);
  for (size_t i = 0; i < w.size(); ++i)
    pulleys.push_back({{"cable", robot.cables[i].name},
                       {"swivel_deg", w[i].swivel_deg},
                       {"wrap_deg", w[i].wrap_deg},
                       {"exit_point", {w[i].exit.x(), w[i].exit.y(), w[i].exit.z()}},
                       {"enters_along", {w[i].enters.x(), w[i].enters.y(), w[i].enters.z()}}});
  j["pulleys"] = pulleys;
  return j;
}

std::string analysis_text(const Robot& robot, const EquilibriumAnalysis& a) {
  std::string t = fmt::format("robot {} ({} cables, {} free coordinates)\n", robot.name, robot.n, a.modal.lambda);
  t += fmt::format("equilibrium pose   x {:.4f}  y {:.4f}  z {:.4f} m   e1 {:.4f}  e2 {:.4f}  e3 {:.4f} rad\n",
                   a.pose[0], a.pose[1], a.pose[2], a.pose[3], a.pose[4], a.pose[5]);
  t += "cable tensions     ";
  for (int i = 0; i < robot.n; ++i) t += fmt::format("{}: {:.2f} N  ", robot.cables[i].name, a.tensions[i]);
  t += "\ncable lengths      ";
  for (int i = 0; i < robot.n; ++i) t += fmt::format("{}: {:.4f} m  ", robot.cables[i].name, a.lengths[i]);
  t += fmt::format("\nstability          {}\n", a.modal.stable ? "stable" : "UNSTABLE");
  t += "natural frequencies";
  for (int j = 0; j < a.modal.lambda; ++j) t += fmt::format("  {:.4f}", a.modal.frequencies_hz[j]);
  t += " Hz\nfree coordinates  ";
  for (int k = 0; k < a.free_motion.split.free_count(); ++k)
    t += fmt::format(" {}", coordinate_name(a.free_motion.split.free_at(k)));
  t += "\n";
  const std::vector<Wrap> w = wraps(robot, a);
  t += "pulleys            (the cable enters along the pulley's z, swivels by sigma, wraps, leaves at B)\n";
  for (size_t i = 0; i < w.size(); ++i) {
    t += fmt::format(
        "  {}: enters along ({:+.2f}, {:+.2f}, {:+.2f}), sigma {:7.2f} deg, wrapped {:6.2f} deg, leaves at "
        "B ({:.4f}, {:.4f}, {:.4f}) m\n",
        robot.cables[i].name, w[i].enters.x(), w[i].enters.y(), w[i].enters.z(), w[i].swivel_deg, w[i].wrap_deg,
        w[i].exit.x(), w[i].exit.y(), w[i].exit.z());
    if (w[i].wrap_deg > 180.0)
      t += fmt::format(
          "  warning: cable {} wraps {:.0f} deg, more than half its pulley: is the pulley's z (the direction the "
          "cable arrives from the winch) the right way round?\n",
          robot.cables[i].name, w[i].wrap_deg);
  }
  return t;
}

}  // namespace cdpr::cli
