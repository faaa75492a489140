// cdpr freq: static equilibrium (from a pose's controlled coordinates, or from cable lengths), then
// tensions, stability and natural frequencies there.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cdpr/statics/hanging_guess.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

namespace cdpr::cli {
namespace {

struct FreqOptions {
  std::string robot;
  std::vector<double> pose, lengths, guess;
  std::vector<std::string> controlled;
  Output out;
};

int run(const FreqOptions& o) {
  Robot robot;
  std::string error;
  if (!load_robot(o.robot, robot, error)) return fail(o.out, "kInvalidRobot", error);
  EquilibriumAnalysis a;
  Status st;
  if (!o.lengths.empty()) {
    if (static_cast<int>(o.lengths.size()) != robot.n)
      return fail(o.out, "kInvalidArgument",
                  fmt::format("--lengths needs n = {} lengths for {}, got {}", robot.n, robot.name, o.lengths.size()));
    VecN<double> l(robot.n);
    for (int i = 0; i < robot.n; ++i) l[i] = o.lengths[i];
    if (!l.allFinite()) return fail(o.out, "kNotFinite", "a cable length is not finite");
    Vec6<double> guess;
    if (!o.guess.empty()) {
      if (!to_pose(o.guess, guess, error)) return fail(o.out, "kInvalidArgument", "--guess: " + error);
    } else {
      const Status g = hanging_pose_guess(robot, l, guess);
      if (g != Status::kOk) return fail(o.out, g, "initial guess from the lengths");
    }
    st = analyse_at_lengths(robot, l, guess, AnalysisOptions{}, a);
  } else {
    Vec6<double> pose;
    if (!to_pose(o.pose, pose, error)) return fail(o.out, "kInvalidArgument", "--pose: " + error);
    CoordinateSplit controlled;
    if (!controlled_split(robot, o.controlled, controlled, error)) return fail(o.out, "kInvalidArgument", error);
    st = analyse_at_controlled(robot, controlled, pose, AnalysisOptions{}, a);
  }
  if (st == Status::kSlackCable && a.slack_cable >= 0)
    return fail(o.out, st, fmt::format("equilibrium (cable {} first)", robot.cables[a.slack_cable].name));
  if (st != Status::kOk) return fail(o.out, st, "equilibrium");
  if (o.out.json) {
    std::printf("%s\n", analysis_json(robot, a).dump(2).c_str());
  } else {
    std::printf("%s", analysis_text(robot, a).c_str());
  }
  return 0;
}

}  // namespace

void add_freq_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<FreqOptions>();
  CLI::App* cmd = app.add_subcommand("freq", "equilibrium, tensions, stability and natural frequencies");
  cmd->add_option("--robot", o->robot, "robot file (YAML)")->required()->check(CLI::ExistingFile);
  auto* pose = cmd->add_option("--pose", o->pose, "x y z e1 e2 e3: the controlled coordinates are held, the rest solved")
                   ->expected(6);
  auto* lengths = cmd->add_option("--lengths", o->lengths, "cable lengths l1 .. ln (m)")->expected(2, 5);
  pose->excludes(lengths);
  cmd->add_option("--guess", o->guess, "initial pose for --lengths")->expected(6)->needs(lengths);
  cmd->add_option("--controlled", o->controlled, "controlled coordinates for --pose (default: x z | x y z | x y z e3 | x y z e2 e3)")
      ->expected(2, 5)
      ->needs(pose);
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, cmd, &exit_code] {
    if (o->pose.empty() && o->lengths.empty()) {
      exit_code = fail(o->out, "kInvalidArgument", "give --pose or --lengths");
      return;
    }
    exit_code = run(*o);
  });
}

}  // namespace cdpr::cli
