// What every `cdpr` subcommand shares: loading the robot, reading poses and controlled-coordinate
// names, and reporting in JSON (design.md §4) or as text, with a non-zero exit on failure.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cdpr/dynamics/cable_elasticity.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/config/controlled_coordinates.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/host/exit_code.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/motion/planner.hpp"

namespace cdpr::cli {

struct Output {
  bool json = false;
};

// The one way a subcommand fails: prints {"status": the error's status name, "error": its message}
// (JSON, on stdout) or "error: <message> (<status>)" (text, on stderr) and returns the exit status
// the one table gives for that status (host/exit_code.hpp: 1 a refusal or an output not written,
// 2 a bad input or option, 3 transient).
int fail(const Output& out, const host::Error& error);
// A lib Status met at `context`: fails with the message "<context>: <what the status means>".
// The same as an Error, for a helper that hands it up.
inline host::Error status_error(Status status, const std::string& context) {
  return host::Error{status, context + ": " + status_message(status)};
}
inline int fail(const Output& out, Status status, const std::string& context) {
  return fail(out, status_error(status, context));
}
// A refused input or option (kInvalidArgument) and a number that is not finite (kNotFinite).
inline host::Error invalid(std::string message) {
  return host::make_error(Status::kInvalidArgument, std::move(message));
}
inline host::Error not_finite(std::string message) {
  return host::make_error(Status::kNotFinite, std::move(message));
}

// Loads and validates (the loader's error: "file: key: reason"); warnings go to stderr. With
// `cables`, the cables' elasticity from the file's `sim` section (the plant's defaults without one).
host::Error load_robot(const std::string& path, Robot& robot, CableElasticity* cables = nullptr);

// `--cables NAME ...`: keeps the robot file's cables with these names, in this order (empty: all).
// The error names the cable the robot lacks (and lists the ones it has).
host::Error apply_cables(Robot& robot, const std::vector<std::string>& names);
// The option itself, for freq, path, plan.
void add_cables_option(CLI::App* cmd, std::vector<std::string>& names);

// Six numbers of `option` → pose; NaN/Inf refused ("--from: pose coordinate e2 is not finite").
host::Error to_pose(const std::vector<double>& v, const std::string& option, Vec6<double>& pose);

// "x y z e1 e2 e3" names or indices 0..5 → the controlled split (defaults per n when empty): the
// programs' reading (host::controlled_split).
host::Error controlled_split(const Robot& robot, const std::vector<std::string>& names, CoordinateSplit& split);

// A pose's values for free coordinates are not held (only where the equilibrium search starts): a
// warning for each non-zero one given with `option` ("--pose", "--from", ...): the programs' too.
using host::free_value_warnings;

// Which point a plan prescribes and why, in words (the linearised zero dynamics along the path).
std::string controlled_point_text(const Robot& robot, const CoordinateSplit& split, const PlanReport& report,
                                  PointChoice choice);

// On kSlackCable at `pose`: the nearest pose with every cable taut along the straight line to the
// middle of the pulleys (same height, angles as given), and whether the pose is above the pulleys.
std::string slack_hint(const Robot& robot, const CoordinateSplit& split, const Vec6<double>& pose,
                       const EquilibriumAnalysis& failed);

// The names of lib's shaper kinds (for option checks and help), in lib's order.
std::vector<std::string> shaper_kind_names();
std::string shaper_kind_list();  // "multi, band, zv, ..."
// The names of lib's laws (law_kind_name: "std", "is", "std-long"), in lib's order.
std::vector<std::string> law_kind_names();

// A number, or null for NaN/Inf (JSON has no NaN).
inline nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json to_json(const Vec6<double>& v);
template <class V>
nlohmann::json to_json_vector(const V& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

// The JSON of an equilibrium analysis: pose, tensions, lengths, stable, frequencies_hz, ...
nlohmann::json analysis_json(const Robot& robot, const EquilibriumAnalysis& a);
// The same as readable text.
std::string analysis_text(const Robot& robot, const EquilibriumAnalysis& a);

}  // namespace cdpr::cli
