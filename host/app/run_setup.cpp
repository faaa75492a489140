#include "cdpr/host/app/run_setup.hpp"

#include <cstdio>
#include <utility>

#include "cdpr/host/canopen/drive_configuration.hpp"
#include "cdpr/host/config/controlled_coordinates.hpp"
#include "cdpr/host/control/event_text.hpp"
#include "cdpr/motion/planner.hpp"

namespace cdpr::host {
namespace {

Error load_robot(const ProgramOptions& o, const RunRequest& request, RunSetup& s) {
  auto loaded = load_robot_file(o.robot_file);
  if (!loaded) return loaded.error();
  s.file = std::move(*loaded);
  for (const std::string& w : s.file.warnings)
    std::fprintf(stderr, "warning: %s: %s\n", o.robot_file.c_str(), w.c_str());
  if (!s.file.winch_given) {
    if (request.real_drives)
      return make_error(Status::kInvalidRobot,
                        o.robot_file +
                            ": a cable has no winch entry (node_id, drum_radius, gear_ratio, counts_per_rev, "
                            "sign, length_offset): real drives need them");
    std::fprintf(
        stderr,
        "warning: %s: a cable has no winch entry: the simulated drives use the defaults (node id = cable index "
        "+ 1, drum radius 0.02 m, 4096 counts per turn)\n",
        o.robot_file.c_str());
  }
  s.plant = s.file.sim;
  if (request.plant) {
    if (Error e = request.plant(s.plant)) return e;
  }
  return Error::ok();
}

Result<std::vector<Vec6<double>>> parse_goals(const ProgramOptions& o) {
  std::vector<double> flat;
  for (const auto& g : o.to_groups) flat.insert(flat.end(), g.begin(), g.end());
  if (flat.size() % 6 != 0)
    return make_error(Status::kInvalidArgument, "--to takes goals of 6 numbers each (x y z e1 e2 e3), got " +
                                                    std::to_string(flat.size()) + " numbers");
  std::vector<Vec6<double>> goals;
  for (size_t k = 0; k < flat.size(); k += 6) goals.push_back(Vec6<double>(&flat[k]));
  if (!goals.empty() && o.from.empty())
    return make_error(Status::kInvalidArgument, "--to needs --from (the pose the platform is at)");
  return goals;
}

// The controller's configuration and the limits every move is checked against.
Error configure(const ProgramOptions& o, const RunRequest& request, RunSetup& s) {
  const Robot& robot = s.robot();
  s.config = control::make_controller_config(robot, o.rate, bus::WinchLimits{o.max_speed, o.max_accel});
  s.config.master.torque = o.torque;
  if (request.configure) {
    if (Error e = request.configure(robot, s.config)) return e;
  }
  // Each drive's EDS (its winch.eds, else the simulated drive's) must have what the master writes and maps.
  if (Error e = canopen::check_drives_before_bring_up(s.file, s.config.master))
    return make_error(e.status, "refused before bring-up: " + e.message);
  auto checker = std::make_unique<control::WinchController>();
  if (const Status st = checker->init(robot, s.config); st != Status::kOk)
    return make_error(st, std::string("invalid drive configuration: ") + status_message(st) +
                              " (node ids 1..127, distinct, not the master's 127; the winches as the robot's)");
  s.limits = checker->limits();
  return Error::ok();
}

Error start_pose(const ProgramOptions& o, RunSetup& s) {
  const Robot& robot = s.robot();
  Result<CoordinateSplit> split = controlled_split(robot, o.controlled);  // cdpr plan's reading
  if (!split) return split.error();
  s.controlled = *split;
  // A value given for a free coordinate is not held: said, as cdpr plan says it.
  std::vector<std::string> warnings = free_value_warnings(s.controlled, "--from", o.from);
  for (const auto& g : o.to_groups)
    for (size_t k = 0; k + 6 <= g.size(); k += 6) {
      const std::vector<std::string> w =
          free_value_warnings(s.controlled, "--to", std::vector<double>(g.begin() + k, g.begin() + k + 6));
      warnings.insert(warnings.end(), w.begin(), w.end());
    }
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  s.start_lengths = VecN<double>::Zero(robot.n);
  for (int i = 0; i < robot.n; ++i) s.start_lengths[i] = robot.cables[i].winch.length_offset;  // zero counts
  s.from_given = !o.from.empty();
  if (!s.from_given) return Error::ok();
  EquilibriumAnalysis eq;
  if (const Status st = analyse_at_controlled(robot, s.controlled, Vec6<double>(o.from.data()), {}, eq);
      st != Status::kOk)
    return make_error(st, std::string("--from is not a stable equilibrium with taut cables: ") + status_message(st));
  s.start_pose = eq.pose;
  s.start_lengths = eq.lengths;
  return Error::ok();
}

void log_planned(size_t k, const PreparedMove& m, const Robot& robot) {
  char b[320];
  const TensionPrediction& tp = m.move.report().tensions;
  const Plan& plan = m.record.plan;
  std::snprintf(
      b, sizeof b,
      "move %zu planned: %.3f s, frequencies %.3f-%.3f Hz, shaper of %d impulses; lowest tension %.2f N (cable "
      "%s, %s cables)",
      k + 1, plan.motion.duration(), m.record.report.f_min, m.record.report.f_max, plan.motion.shaper.count,
      tp.min_tension[tp.worst_cable], robot.cables[tp.worst_cable].name, tp.elastic ? "elastic" : "rigid");
  log_line(0, b);
}

// Why the planner refused a move, in the options' words: the multi-mode shaper's band (its middle
// amplitudes ½ − a turn negative beyond 5:1), the band shaper's, or the status's own words.
std::string plan_refusal(const MoveRequest& req, const PlanReport& r, Status st) {
  if (st == Status::kInvalidArgument && req.kind != LawKind::kStandard && req.shaper == ShaperKind::kMulti &&
      r.design_f_max > 5.0 * r.design_f_min) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "the multi-mode shaper (--shaper multi) covers a band of at most 5:1, and this move's is %.3f-%.3f "
                  "Hz (the free motion along the path and the internal dynamics; --shaper band covers any band)",
                  r.design_f_min, r.design_f_max);
    return b;
  }
  if (st == Status::kNoConvergence && req.kind != LawKind::kStandard && req.shaper == ShaperKind::kBand) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "the band shaper (--shaper band) found no shaper within --tolerance for this move's band %.3f-%.3f "
                  "Hz (%.0f:1: the free motion along the path and the internal dynamics) in up to 12 periods of its "
                  "lowest frequency",
                  r.design_f_min, r.design_f_max, r.design_f_max / r.design_f_min);
    return b;
  }
  return status_message(st);
}

// One goal planned and checked from `at`; an Error when refused (the reason in the words of the options).
Error plan_goal(const RunSetup& s, const RunRequest& request, const MoveDefaults& defaults, const std::string& law,
                size_t k, const Vec6<double>& at, const Vec6<double>& goal, PreparedMove& m) {
  const Robot& robot = s.robot();
  const MoveRequest req = defaults.request(at, goal, s.controlled);
  m.law = law;
  m.record.law = defaults.law;
  m.record.shaper = defaults.shaper;
  Status st = plan_move(robot, req, m.record.plan, m.record.report);
  const Status planned = st;
  if (st == Status::kOk) st = control::check_move(robot, s.limits, m.record.plan, m.move);
  m.record.check = m.move.report();
  if (st == Status::kSlackCable && request.force) {
    // Refused for its tensions; run anyway without that check (the winch limits still hold).
    m.forced = true;
    m.refusal = refusal_text(robot, m.move.report());
    Plan unchecked = m.record.plan;
    unchecked.min_tension = -1e300;
    st = control::check_move(robot, s.limits, unchecked, m.move);
  }
  if (st != Status::kOk) {
    const std::string why = planned != Status::kOk && st == planned ? plan_refusal(req, m.record.report, st)
                            : m.move.report().status == st
                                ? refusal_text(robot, m.move.report(), "--max-cable-speed", "--max-cable-accel")
                                : status_message(st);
    return make_error(st, "move " + std::to_string(k + 1) + " (" + law + ") is refused before any motion: " + why +
                              (st == Status::kSlackCable && !request.force ? " (--force runs it anyway)" : ""));
  }
  m.record.text = m.forced ? "refused: " + m.refusal + "; run anyway (--force)" : "accepted";
  return Error::ok();
}

}  // namespace

Error plan_goal_spec(const RunSetup& s, const RunRequest& request, const std::string& law, std::size_t k,
                     const Vec6<double>& at, const GoalSpec& g, PreparedMove& m) {
  MoveDefaults d = s.defaults;
  std::string name = law;
  if (g.unshaped) {  // the trapezoid alone: it leaves the platform ringing at every mode it excites
    d.law = LawKind::kStandard;
    d.T = g.T;
    d.alpha = g.alpha;
    name = law_kind_name(LawKind::kStandard);
  } else if (g.robust) {
    d.shaper = ShaperKind::kBand;
  }
  if (Error e = plan_goal(s, request, d, name, k, at, g.goal, m)) return e;
  m.hold = g.hold;
  m.tag = g.tag;
  m.unshaped = g.unshaped;
  return Error::ok();
}

namespace {

Error plan_goals(const ProgramOptions& o, const RunRequest& request, std::vector<GoalSpec> goals, RunSetup& s) {
  const Robot& robot = s.robot();
  s.defaults = MoveDefaults{};
  o.move.apply(s.defaults);
  s.defaults.min_tension = request.min_tension;
  s.defaults.hold_time = request.hold_time;
  s.defaults.control_period = s.period();
  s.defaults.controlled = s.controlled;  // a goal over LCM is the same coordinates as --to
  if (!o.rigid_cables) s.defaults.elasticity = cable_elasticity(s.plant);
  if (request.goals) {
    if (Error e = request.goals(s, goals)) return e;
  }
  Vec6<double> at = s.start_pose;
  for (size_t k = 0; k < goals.size(); ++k) {
    const GoalSpec& g = goals[k];
    if (null_move(at, g.goal, s.controlled)) {
      std::printf("goal %zu: nothing to do: its controlled coordinates are where the platform is then (skipped)\n",
                  k + 1);
      continue;
    }
    auto m = std::make_unique<PreparedMove>();
    if (Error e = plan_goal_spec(s, request, o.move.law, k, at, g, *m)) return e;
    if (request.log_plans) log_planned(k, *m, robot);
    EquilibriumAnalysis next;
    at = analyse_at_lengths(robot, m->move.report().tensions.held_lengths, m->record.plan.goal, {}, next) == Status::kOk
             ? next.pose
             : m->record.plan.goal;
    s.moves.push_back(std::move(m));
  }
  return Error::ok();
}

}  // namespace

void log_line(double t, const std::string& what) {
  std::printf("[%9.3f s] %s\n", t, what.c_str());
  std::fflush(stdout);
}

std::vector<const control::CheckedMove*> RunSetup::checked_moves() const {
  std::vector<const control::CheckedMove*> out;
  for (const auto& m : moves) out.push_back(&m->move);
  return out;
}

std::vector<PlanRecord> RunSetup::plan_records() const {
  std::vector<PlanRecord> out;
  for (const auto& m : moves) out.push_back(m->record);
  return out;
}

Result<std::unique_ptr<RunSetup>> prepare_run(const ProgramOptions& o, const RunRequest& request) {
  auto s = std::make_unique<RunSetup>();
  if (Error e = load_robot(o, request, *s)) return e;
  auto parsed = parse_goals(o);
  if (!parsed) return parsed.error();
  std::vector<GoalSpec> goals;
  for (const Vec6<double>& g : *parsed) {
    goals.emplace_back();
    goals.back().goal = g;
  }
  if (Error e = configure(o, request, *s)) return e;
  if (Error e = start_pose(o, *s)) return e;
  if (Error e = plan_goals(o, request, std::move(goals), *s)) return e;
  return s;
}

}  // namespace cdpr::host
