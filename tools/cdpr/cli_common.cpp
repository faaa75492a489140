#include "cli_common.hpp"

#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/motion/input_shaper.hpp"
#include "cdpr/motion/planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "cdpr/host/config/controlled_coordinates.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/exit_code.hpp"

namespace cdpr::cli {

int fail(const Output& out, const host::Error& error) {
  const char* status = status_name(error.status);
  if (out.json) {
    std::printf("%s\n", nlohmann::json{{"status", status}, {"error", error.message}}.dump(2).c_str());
  } else {
    std::fprintf(stderr, "error: %s (%s)\n", error.message.c_str(), status);
  }
  return host::exit_status(error.status);
}

host::Error load_robot(const std::string& path, Robot& robot, CableElasticity* cables) {
  const host::Result<host::RobotFile> r = host::load_robot_file(path);
  if (!r) return r.error();
  robot = r->robot;
  if (cables) *cables = host::cable_elasticity(r->sim);
  for (const std::string& w : r->warnings) std::fprintf(stderr, "warning: %s: %s\n", path.c_str(), w.c_str());
  return host::Error::ok();
}

host::Error apply_cables(Robot& robot, const std::vector<std::string>& names) {
  if (names.empty()) return host::Error::ok();
  std::string have;
  for (int i = 0; i < robot.n; ++i) have += std::string(i ? ", " : "") + robot.cables[i].name;
  int idx[kMaxCables];
  if (names.size() < 2 || static_cast<int>(names.size()) > robot.n)
    return invalid(
        fmt::format("--cables: give 2 to {} of the robot's cables ({}), got {}", robot.n, have, names.size()));
  for (std::size_t k = 0; k < names.size(); ++k) {
    idx[k] = -1;
    for (int i = 0; i < robot.n; ++i)
      if (names[k] == robot.cables[i].name) idx[k] = i;
    if (idx[k] < 0) return invalid(fmt::format("--cables: the robot has no cable '{}' (it has {})", names[k], have));
  }
  Robot sub;
  if (select_cables(robot, idx, static_cast<int>(names.size()), sub) != Status::kOk)
    return invalid("--cables: a cable is named twice");
  std::snprintf(sub.name, kNameCapacity, "%.*s-%zuc", kNameCapacity - 5, robot.name, names.size());
  const RobotError e = validate_robot(sub);
  if (!e.ok())
    return host::make_error(Status::kInvalidRobot,
                            fmt::format("--cables: the robot with these cables is not valid: {}: {}", e.key, e.reason));
  robot = sub;
  return host::Error::ok();
}

void add_cables_option(CLI::App* cmd, std::vector<std::string>& names) {
  cmd->add_option("--cables", names, "use only these cables of the robot file (names, in this order)")
      ->expected(2, kMaxCables)
      ->type_name("NAME ..");
}

host::Error to_pose(const std::vector<double>& v, const std::string& option, Vec6<double>& pose) {
  if (v.size() != 6) return invalid(fmt::format("{}: a pose has 6 numbers (x y z e1 e2 e3), got {}", option, v.size()));
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(v[k]))
      return not_finite(fmt::format("{}: pose coordinate {} is not finite", option, coordinate_name(k)));
    pose[k] = v[k];
  }
  return host::Error::ok();
}

host::Error controlled_split(const Robot& robot, const std::vector<std::string>& names, CoordinateSplit& split) {
  host::Result<CoordinateSplit> r = host::controlled_split(robot, names);  // the programs' reading too
  if (!r) return r.error();
  split = *r;
  return host::Error::ok();
}

namespace {
std::string coordinate_list(const CoordinateSplit& split, bool controlled) {
  std::string s;
  const int count = controlled ? split.n : split.free_count();
  for (int k = 0; k < count; ++k)
    s += fmt::format("{}{}", k ? " " : "", coordinate_name(controlled ? split.dependent_at(k) : split.free_at(k)));
  return s;
}

std::string eigen_text(const ZeroDynamics& z) {
  std::string s;
  for (int i = 0; i < z.lambda; ++i)
    s += std::fabs(z.imaginary[i]) > 0.0 ? fmt::format("{}{:+.1f}{:+.1f}i", i ? ", " : "", z.real[i], z.imaginary[i])
                                         : fmt::format("{}{:+.1f}", i ? ", " : "", z.real[i]);
  return s + " 1/s^2";
}
}  // namespace

std::string controlled_point_text(const Robot& robot, const CoordinateSplit& split, const PlanReport& r,
                                  PointChoice choice) {
  const ZeroDynamicsAlongPath& o = r.origin_zero_dynamics;
  const std::string held = coordinate_list(split, true), free = coordinate_list(split, false);
  if (!o.checked) return "controlled point: P (the platform frame's origin)";
  if (o.stable)
    return fmt::format(
        "controlled point: P (the platform frame's origin): with {} of P prescribed the free coordinates {} "
        "oscillate about the path (linearised internal dynamics, at worst {} at s = {:.2f})",
        held, free, eigen_text(o.worst), o.worst_s);
  std::string t = fmt::format(
      "with {} of P (the platform frame's origin) prescribed, the internal dynamics are unstable on this path: the "
      "free "
      "coordinates {} would run away ",
      held, free);
  t += o.worst.growth_rate >= 1e300
           ? fmt::format("(M_f is singular at s = {:.2f}: P's motion does not determine them)", o.worst_s)
           : fmt::format(
                 "(linearised at rest at s = {:.2f} of the path: eigenvalues {}, a growth of "
                 "{:.1f} /s)",
                 o.worst_s, eigen_text(o.worst), o.worst.growth_rate);
  t += ", although the equilibria with the cable lengths held are stable";
  if (r.point == ControlledPoint::kOrigin) {
    const ZeroDynamicsAlongPath& g = r.zero_dynamics;
    return t +
           (choice == PointChoice::kAsGiven
                ? " (--keep-point: no other point is tried)"
                : fmt::format("; no point tried (the centre of mass{}, points on the platform's z axis through it) is "
                              "stable either",
                              g.checked ? fmt::format(": {}", eigen_text(g.worst)) : std::string()));
  }
  const Vec3<double>& c = r.controlled_point;
  const double from_com = (c - robot.com).norm();
  t += fmt::format(
      ". Planned instead with {} as the controlled point (P->C = [{:.3f}, {:.3f}, {:.3f}] m in the platform "
      "frame{}): {} of that point follow the law, and its internal dynamics are stable (at worst {} at s = {:.2f}). "
      "The start and goal poses are the same, and every pose printed is P's.",
      r.point == ControlledPoint::kCentreOfMass ? "the centre of mass G"
                                                : "the stable point nearest the centre of mass",
      c.x(), c.y(), c.z(), r.point == ControlledPoint::kCentreOfMass ? "" : fmt::format(", {:.3f} m from G", from_com),
      held, eigen_text(r.zero_dynamics.worst), r.zero_dynamics.worst_s);
  return t;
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
  // The modes are computed in the best-conditioned split of the pose (choose_split), which need not be
  // the controlled one: it names the modal coordinates only (the frequencies do not depend on it).
  t += " Hz\nmodal coordinates ";
  for (int k = 0; k < a.free_motion.split.free_count(); ++k)
    t += fmt::format(" {}", coordinate_name(a.free_motion.split.free_at(k)));
  t += "  (the modes' coordinates, chosen for conditioning; not the held ones)\n";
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
  // A flipped z loads silently and shows as a wrap unlike the others' (58 deg among 123s): flag a
  // cable whose wrap is 40 deg or more from the median of the robot's cables while its swivel axis
  // points against the others', which all point alike (winches on the floor: every z up).
  if (w.size() >= 3) {
    std::vector<double> sorted;
    for (const Wrap& x : w) sorted.push_back(x.wrap_deg);
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (size_t i = 0; i < w.size(); ++i) {
      bool others_alike = true, against = true;
      for (size_t a = 0; a < w.size(); ++a) {
        if (a == i) continue;
        against = against && robot.cables[a].z.dot(robot.cables[i].z) < 0.0;
        for (size_t b = a + 1; b < w.size(); ++b)
          if (b != i) others_alike = others_alike && robot.cables[a].z.dot(robot.cables[b].z) > 0.9;
      }
      if (others_alike && against && std::fabs(w[i].wrap_deg - median) >= 40.0)
        t += fmt::format(
            "  warning: cable {} wraps {:.0f} deg, the robot's other cables about {:.0f} deg: is its pulley's z "
            "(the direction the cable arrives from the winch) flipped?\n",
            robot.cables[i].name, w[i].wrap_deg, median);
    }
  }
  return t;
}

}  // namespace cdpr::cli
