// cdpr freq: static equilibrium (from a pose's controlled coordinates, or from cable lengths), then
// tensions, stability and natural frequencies there.
#include <cstdio>
#include <cmath>
#include <algorithm>
#include <memory>

#include <fmt/format.h>

#include "cdpr/dynamics/catenary_modes.hpp"
#include "cdpr/dynamics/string_modes.hpp"
#include "cdpr/statics/catenary_equilibrium.hpp"
#include "cdpr/statics/hanging_guess.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

namespace cdpr::cli {
namespace {

struct FreqOptions {
  std::vector<std::string> cables;  // --cables: the attached subset
  double margin = 1.0;              // N: a tension below this is at the edge of the workspace
  std::string robot;
  std::vector<double> pose, lengths, guess;
  std::vector<std::string> controlled;
  Output out;
};

// What a person should hear beside the numbers of an equilibrium.
std::vector<std::string> equilibrium_warnings(const Robot& robot, const EquilibriumAnalysis& a, double margin) {
  // An equilibrium that exists only just (a cable at a few newtons or at 1e-11 N) is no place to work:
  // the smallest disturbance slackens that cable. Say so beside the numbers.
  std::vector<std::string> warnings;
  for (int i = 0; i < robot.n; ++i)
    if (a.tensions[i] < margin)
      warnings.push_back(
          fmt::format("cable {}'s tension is {:.3g} N, below the {:.3g} N margin (--tension-margin): the pose "
                      "is at the edge of the workspace, the smallest disturbance slackens that cable",
                      robot.cables[i].name, a.tensions[i], margin));
  // Numbers no cable robot of this kind shows point at a unit slip in the file (attachments in
  // millimetres gave 991 N on a 2 kg plate; a mass in grams, 10 kN) or at a pose hanging on edge.
  const double weight = robot.mass * robot.gravity.norm();
  if (a.tensions.maxCoeff() > 20.0 * weight)
    warnings.push_back(
        fmt::format("a tension of {:.4g} N holds a platform of {:.4g} N weight ({:.0f}x): check the file's units "
                    "(attachments, pulley points, mass)",
                    a.tensions.maxCoeff(), weight, a.tensions.maxCoeff() / weight));
  {
    PoseKinematics<double> kin;
    if (compute_pose_kinematics(robot, a.pose, kin) == Status::kOk) {
      const double tilt = std::acos(std::clamp(kin.R(2, 2), -1.0, 1.0)) * 180.0 / kPi;
      if (tilt > 60.0)
        warnings.push_back(
            fmt::format("the platform hangs tilted {:.0f} deg from level: check the attachment points and "
                        "the centre of mass",
                        tilt));
    }
  }
  return warnings;
}

// Heavy cables (issue 37): the same paid-out lengths hang as elastic catenaries. How far the massless
// model's pose and tensions are from them is the validity figure of the pose; past 1 % a warning.
constexpr double kValidityWarning = 0.01;
constexpr int kStringModes = 3;  // each cable's lowest transverse modes reported

// Cable i's k-th transverse mode (taut string, its mean tension over the span).
double string_mode_hz(const Robot& robot, const CatenaryEquilibrium<double>& eq, int i, int k) {
  const double tension = 0.5 * (eq.tensions[i] + eq.tensions_pulley[i]);
  return taut_string_frequency(k, eq.cables[i].free_length, tension, robot.cables[i].mass_per_length);
}

struct HeavyCableResult {
  bool computed = false;
  CatenaryEquilibrium<double> eq;
  CatenaryModes modes;         // the platform's six on catenaries
  double tension_error = 0.0;  // max_i |τ_massless − T_A| / T_A
  double pose_error_m = 0.0, pose_error_rad = 0.0;
};

Status heavy_cable_statics(const Robot& robot, const EquilibriumAnalysis& a, HeavyCableResult& h) {
  NewtonOptions options;
  options.tolerance = 1e-10;  // above the forces' rounding floor EA/l · eps · |A| of stiff, long cables
  const Status st = catenary_equilibrium_from_lengths(robot, a.lengths, a.pose, options, h.eq);
  if (st != Status::kOk) return st;
  const Status m = catenary_modes(robot, a.lengths, h.eq.pose, h.modes);
  if (m != Status::kOk) return m;
  h.computed = true;
  for (int i = 0; i < robot.n; ++i)
    h.tension_error = std::max(h.tension_error, std::fabs(a.tensions[i] - h.eq.tensions[i]) / h.eq.tensions[i]);
  h.pose_error_m = (a.pose.head<3>() - h.eq.pose.head<3>()).norm();
  h.pose_error_rad = (a.pose.tail<3>() - h.eq.pose.tail<3>()).norm();
  return Status::kOk;
}

void heavy_cable_warnings(const Robot& robot, const HeavyCableResult& h, std::vector<std::string>& warnings) {
  double weight = 0.0;
  for (int i = 0; i < robot.n; ++i)
    weight += robot.cables[i].mass_per_length * robot.gravity.norm() * h.eq.cables[i].free_length;
  if (h.tension_error > kValidityWarning)
    warnings.push_back(fmt::format(
        "the massless model is off by {:.1f} % in tension and {:.3f} m in position at these cable lengths (the "
        "cables weigh {:.1f} N against the platform's {:.1f} N): the elastic catenary's pose and tensions are "
        "under 'catenary', with the platform's six frequencies on catenaries",
        100.0 * h.tension_error, h.pose_error_m, weight, robot.mass * robot.gravity.norm()));
  // A cable mode among the platform's couples with them: a shaper for the platform alone leaves it ringing.
  const double f_lo = h.modes.frequencies_hz.minCoeff(), f_hi = h.modes.frequencies_hz.maxCoeff();
  for (int i = 0; i < robot.n; ++i) {
    for (int k = 1; k <= kStringModes; ++k) {
      const double f = string_mode_hz(robot, h.eq, i, k);
      if (f >= f_lo && f <= f_hi) {
        warnings.push_back(
            fmt::format("cable {}'s transverse mode {} ({:.3f} Hz) lies among the platform's modes "
                        "on catenaries ({:.3f}-{:.3f} Hz): they couple",
                        robot.cables[i].name, k, f, f_lo, f_hi));
        break;
      }
    }
  }
}

nlohmann::json heavy_cable_json(const Robot& robot, const HeavyCableResult& h) {
  VecN<double> free(h.eq.tensions.size());
  nlohmann::json strings = nlohmann::json::array();
  for (int i = 0; i < free.size(); ++i) {
    free[i] = h.eq.cables[i].free_length;
    nlohmann::json f = nlohmann::json::array();
    for (int k = 1; k <= kStringModes; ++k) f.push_back(string_mode_hz(robot, h.eq, i, k));
    strings.push_back(f);
  }
  return {
      {"pose", to_json(h.eq.pose)},
      {"tensions", to_json_vector(h.eq.tensions)},
      {"tensions_pulley", to_json_vector(h.eq.tensions_pulley)},
      {"tensions_lowest", to_json_vector(h.eq.tensions_lowest)},
      {"free_lengths", to_json_vector(free)},
      {"iterations", h.eq.report.iterations},
      {"string_modes_hz", strings},
      {"frequencies_hz", to_json(h.modes.frequencies_hz)},
      {"stable", h.modes.stable},
      {"validity",
       {{"tension_error", h.tension_error}, {"pose_error_m", h.pose_error_m}, {"pose_error_rad", h.pose_error_rad}}}};
}

std::string heavy_cable_text(const Robot& robot, const HeavyCableResult& h) {
  const Vec6<double>& p = h.eq.pose;
  std::string t =
      fmt::format("catenary (weight)  x {:.4f}  y {:.4f}  z {:.4f} m   e1 {:.4f}  e2 {:.4f}  e3 {:.4f} rad\n", p[0],
                  p[1], p[2], p[3], p[4], p[5]);
  t += "  at the platform  ";
  for (int i = 0; i < robot.n; ++i) t += fmt::format("{}: {:.2f} N  ", robot.cables[i].name, h.eq.tensions[i]);
  t += "\n  at the pulley    ";
  for (int i = 0; i < robot.n; ++i) t += fmt::format("{}: {:.2f} N  ", robot.cables[i].name, h.eq.tensions_pulley[i]);
  t += "\n  platform modes   ";
  for (int k = 0; k < 6; ++k) t += fmt::format(" {:.4f}", h.modes.frequencies_hz[k]);
  t +=
      fmt::format(" Hz ({}; all six coordinates, the cables' sag and stretch)", h.modes.stable ? "stable" : "UNSTABLE");
  t += "\n  cable modes      ";
  for (int i = 0; i < robot.n; ++i) {
    t += fmt::format("{}:", robot.cables[i].name);
    for (int k = 1; k <= kStringModes; ++k) t += fmt::format(" {:.3f}", string_mode_hz(robot, h.eq, i, k));
    t += " Hz  ";
  }
  t += fmt::format("\n  massless model off by {:.2f} % in tension, {:.4f} m and {:.4f} rad in pose\n",
                   100.0 * h.tension_error, h.pose_error_m, h.pose_error_rad);
  return t;
}

int run(const FreqOptions& o) {
  Robot robot;
  if (const host::Error e = load_robot(o.robot, robot)) return fail(o.out, e);
  if (const host::Error e = apply_cables(robot, o.cables)) return fail(o.out, e);
  EquilibriumAnalysis a;
  Status st;
  if (!o.lengths.empty()) {
    if (static_cast<int>(o.lengths.size()) != robot.n)
      return fail(o.out, invalid(fmt::format("--lengths needs n = {} lengths for {}, got {}", robot.n, robot.name,
                                             o.lengths.size())));
    VecN<double> l(robot.n);
    for (int i = 0; i < robot.n; ++i) l[i] = o.lengths[i];
    if (!l.allFinite()) return fail(o.out, not_finite("a cable length is not finite"));
    // Lengths no pose can have: two cables whose pulleys are farther apart than the cables, the
    // pulleys' rims and the attachments' spread on the platform can span.
    for (int i = 0; i < robot.n; ++i)
      for (int k = i + 1; k < robot.n; ++k) {
        const Cable& a = robot.cables[i];
        const Cable& b = robot.cables[k];
        const double apart = (a.d - b.d).norm();
        const double reach = l[i] + l[k] + (a.attachment - b.attachment).norm() + 2.0 * (a.radius + b.radius);
        if (apart > reach)
          return fail(o.out,
                      invalid(fmt::format(
                          "--lengths: cables {} and {} cannot both reach the platform: their pulleys are {:.3f} m "
                          "apart, but {:.3f} + {:.3f} m of cable and the platform span at most {:.3f} m",
                          a.name, b.name, apart, l[i], l[k], reach)));
      }
    Vec6<double> guess;
    if (!o.guess.empty()) {
      if (const host::Error e = to_pose(o.guess, "--guess", guess)) return fail(o.out, e);
    } else {
      const Status g = hanging_pose_guess(robot, l, guess);
      if (g != Status::kOk) return fail(o.out, g, "initial guess from the lengths");
    }
    st = analyse_at_lengths(robot, l, guess, AnalysisOptions{}, a);
  } else {
    Vec6<double> pose;
    if (const host::Error e = to_pose(o.pose, "--pose", pose)) return fail(o.out, e);
    CoordinateSplit controlled;
    if (const host::Error e = controlled_split(robot, o.controlled, controlled)) return fail(o.out, e);
    for (const std::string& w : free_value_warnings(controlled, "--pose", o.pose))
      std::fprintf(stderr, "warning: %s\n", w.c_str());
    st = analyse_at_controlled(robot, controlled, pose, AnalysisOptions{}, a);
  }
  if (st == Status::kSlackCable && a.slack_cable >= 0) {
    std::string where = fmt::format("equilibrium (cable {} first)", robot.cables[a.slack_cable].name);
    if (o.lengths.empty()) {  // a pose: how far it is from one where the cables are taut
      Vec6<double> pose;
      CoordinateSplit controlled;
      if (!to_pose(o.pose, "--pose", pose) && !controlled_split(robot, o.controlled, controlled))
        where += ": " + slack_hint(robot, controlled, pose, a);
    } else {
      where += ": with these lengths no pose keeps every cable taut (one is too long for the others)";
    }
    return fail(o.out, st, where);
  }
  if (st == Status::kNoConvergence)
    return fail(o.out, st,
                fmt::format("equilibrium (Newton stopped after {} iterations with the residual at {:.3g})",
                            a.report.iterations, a.report.residual));
  if (st != Status::kOk) return fail(o.out, st, "equilibrium");
  std::vector<std::string> warnings = equilibrium_warnings(robot, a, o.margin);
  HeavyCableResult heavy;
  if (robot.heavy_cables()) {
    const Status h = heavy_cable_statics(robot, a, heavy);
    if (h != Status::kOk) return fail(o.out, h, "the elastic catenary's equilibrium at these lengths");
    heavy_cable_warnings(robot, heavy, warnings);
  }
  if (o.out.json) {
    nlohmann::json j = analysis_json(robot, a);
    // The top level is the massless model's (as before), whose cables pull the same at both ends; the
    // heavy cables' two ends differ by about their weight: `catenary.tensions` and `.tensions_pulley`.
    j["tensions_pulley"] = to_json_vector(a.tensions);
    if (heavy.computed) j["catenary"] = heavy_cable_json(robot, heavy);
    j["warnings"] = warnings;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s", analysis_text(robot, a).c_str());
    if (heavy.computed) std::printf("%s", heavy_cable_text(robot, heavy).c_str());
    for (const std::string& w : warnings) std::printf("warning: %s\n", w.c_str());
  }
  return 0;
}

}  // namespace

void add_freq_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<FreqOptions>();
  CLI::App* cmd = app.add_subcommand("freq", "equilibrium, tensions, stability and natural frequencies");
  add_cables_option(cmd, o->cables);
  cmd->add_option("--robot", o->robot, "robot file (YAML)")->required()->check(CLI::ExistingFile);
  auto* pose =
      cmd->add_option("--pose", o->pose, "x y z e1 e2 e3: the controlled coordinates are held, the rest solved")
          ->expected(6);
  auto* lengths = cmd->add_option("--lengths", o->lengths, "cable lengths l1 .. ln (m), one per cable")
                      ->expected(1, 5)
                      ->type_name("L1 .. Ln");
  pose->excludes(lengths);
  cmd->add_option("--guess", o->guess, "initial pose for --lengths")->expected(6)->needs(lengths);
  cmd->add_option("--controlled", o->controlled,
                  "controlled coordinates for --pose (default: x z | x y z | x y z e3 | x y z e2 e3)")
      ->type_name("C1 .. Cn")
      ->expected(2, 5)
      ->needs(pose);
  cmd->add_option("--tension-margin", o->margin, "warn when a cable's tension is below this (N)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, cmd, &exit_code] {
    if (o->pose.empty() && o->lengths.empty()) {
      exit_code = fail(o->out, invalid("give --pose or --lengths"));
      return;
    }
    exit_code = run(*o);
  });
}

}  // namespace cdpr::cli
