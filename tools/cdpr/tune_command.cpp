// `cdpr tune`: the shortest move that keeps every tension above the minimum and the residual (the
// peak |free coordinate - its goal value| after arrival, kResidualDefinition) below a bound, every
// candidate judged by the simulated internal dynamics (the planner's dry run, with the elastic
// tension prediction), not by the linear bound. The search: the move is analysed once; then for each
// law family (unshaped, or shaped by each shaper kind and tolerance), each acceleration fraction and
// jerk time, the trapezoid duration T over a geometric grid, and every boundary on that grid (a T
// that fails followed by one that holds) refined by bisection.
// The output: the best plan, and the Pareto front of duration against residual over every accepted
// candidate (a table, a PNG, JSON).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "cdpr/control/move_check.hpp"
#include "cdpr/host/app/winch_limit_options.hpp"
#include "cdpr/motion/planner.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "gnuplot_plot.hpp"

namespace cdpr::cli {
namespace {

struct TuneOptions {
  std::string robot, plot;
  std::vector<double> from, to, alphas{0.15, 0.25, 0.35, 0.5}, jerk_times{0.0};
  std::vector<std::string> shapers{"multi", "band", "zvd", "ei"};
  std::vector<double> tolerances{0.02, 0.05, 0.1};
  std::vector<double> dampings{0.0};  // damping ratios the shapers are designed for
  double max_residual = 0.02, min_tension = 1.0, t_min = 0.4, t_max = 5.0, rate = host::kDefaultControlRate, hold = 2.0;
  int t_steps = 12, refine = 6, jobs = 0;  // jobs 0: every core
  std::vector<std::string> controlled;
  double max_speed = host::kDefaultMaxCableSpeed, max_accel = host::kDefaultMaxCableAccel;  // as the programs take them
  bool rigid_cables = false, unshaped = true;
  Output out;
};

struct Family {
  LawKind kind = LawKind::kStandard;
  ShaperKind shaper = ShaperKind::kMulti;
  double tolerance = 0.05, alpha = 0.2, jerk_time = 0.0, zeta = 0.0;
  std::string label() const {
    std::string s = kind == LawKind::kStandard ? "unshaped" : fmt::format("{}", shaper_kind_name(shaper));
    if (kind != LawKind::kStandard && (shaper == ShaperKind::kBand || shaper == ShaperKind::kEi))
      s += fmt::format(" tol {:g}", tolerance);
    if (kind != LawKind::kStandard && zeta > 0) s += fmt::format(" zeta {:g}", zeta);
    s += fmt::format(", alpha {:g}", alpha);
    if (jerk_time > 0) s += fmt::format(", jerk {:g} s", jerk_time);
    return s;
  }
};

struct Candidate {
  Family family;
  double T = 0.0, duration = 0.0, residual = 0.0, lowest = 0.0;
  double peak_speed = 0.0, peak_accel = 0.0;  // over the move, any cable (m/s, m/s²)
  // kOk: every tension clears the minimum (plus margin when elastic) and every setpoint step the
  // winch limits (the programs' own check, control::check_move); else why not.
  Status status = Status::kOk;
  bool meets() const { return status == Status::kOk; }
};

// One candidate: the law from the analysed move, its dry run.
Candidate judge(const Robot& robot, const control::SetpointLimits& limits, const MoveRequest& base,
                const MoveAnalysis& analysis, const Family& f, double T) {
  Candidate c;
  c.family = f;
  c.T = T;
  MoveRequest r = base;
  r.kind = f.kind;
  r.shaper = f.shaper;
  r.v_tol = f.tolerance;
  r.zeta = f.zeta;
  r.alpha = f.alpha;
  r.jerk_time = f.jerk_time;
  r.T = T;
  Plan plan;
  PlanReport report;
  c.status = plan_law(r, analysis, plan, report);
  if (c.status != Status::kOk) return c;
  c.duration = plan.motion.duration();
  auto checked = std::make_unique<control::CheckedMove>();
  c.status = control::check_move(robot, limits, plan, *checked);
  const control::MoveReport& m = checked->report();
  const TensionPrediction& p = m.tensions;
  if (p.residual_amplitude.size() > 0) c.residual = p.residual_amplitude.maxCoeff();
  if (p.min_tension.size() > 0) c.lowest = p.min_tension.minCoeff();
  for (int i = 0; i < robot.n; ++i) {
    c.peak_speed = std::max(c.peak_speed, m.peaks.rate[i]);
    c.peak_accel = std::max(c.peak_accel, m.peaks.accel[i]);
  }
  if (!(std::isfinite(c.residual) && std::isfinite(c.lowest)) && c.status == Status::kOk) c.status = Status::kNotFinite;
  return c;
}

// Judges `jobs` on every core; results in the jobs' order.
template <class Job>
std::vector<Candidate> judge_all(const std::vector<Job>& jobs, const std::function<Candidate(const Job&)>& run,
                                 int threads_wanted) {
  std::vector<Candidate> out(jobs.size());
  std::atomic<size_t> next{0};
  const unsigned workers = threads_wanted > 0 ? static_cast<unsigned>(threads_wanted)
                                              : std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::thread> threads;
  for (unsigned w = 0; w < workers; ++w)
    threads.emplace_back([&] {
      for (size_t k; (k = next.fetch_add(1)) < jobs.size();) out[k] = run(jobs[k]);
    });
  for (auto& t : threads) t.join();
  return out;
}

// The candidate as a command that runs as printed: `cdpr plan` (its analysis) or `cdpr-sim` (the
// programs' options: the same move, the same winch limits). T rounded up to 0.1 ms: the bisection
// ends on the feasible side of a boundary, and a longer T stays there (a rounded-down one might not).
std::string command_line(const TuneOptions& o, const Candidate& b, const std::string& program) {
  const bool sim = program == "cdpr-sim";
  auto pose = [](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += fmt::format(" {:g}", x);
    return s;
  };
  std::string c = fmt::format("{} --robot {} --from{} --to{}", program, o.robot, pose(o.from), pose(o.to));
  if (!o.controlled.empty()) {
    c += " --controlled";
    for (const std::string& name : o.controlled) c += " " + name;
  }
  c += fmt::format(" --law {}", b.family.kind == LawKind::kStandard ? "std" : "is");
  if (b.family.kind != LawKind::kStandard) {
    c += fmt::format(" --shaper {} --tolerance {:g}", shaper_kind_name(b.family.shaper), b.family.tolerance);
    if (b.family.zeta > 0) c += fmt::format(" --damping {:g}", b.family.zeta);
  }
  c += fmt::format(" --T {:.4f} --alpha {:g}", std::ceil(b.T * 1e4) / 1e4, b.family.alpha);
  if (b.family.jerk_time > 0) c += fmt::format(" --jerk-time {:g}", b.family.jerk_time);
  c += fmt::format(" --rate {:g} --min-tension {:g}", o.rate, o.min_tension);
  if (o.rigid_cables) c += sim ? " --rigid-prediction" : " --rigid-cables";
  if (sim) c += fmt::format(" --max-cable-speed {:g} --max-cable-accel {:g}", o.max_speed, o.max_accel);
  return c;
}

// The request and the winch limits from the options, or why not.
host::Error prepare(const TuneOptions& o, Robot& robot, MoveRequest& req, control::SetpointLimits& limits) {
  if (host::Error e = load_robot(o.robot, robot, &req.elasticity)) return e;
  if (o.rigid_cables) req.elasticity.ea = 0.0;
  if (host::Error e = to_pose(o.from, "--from", req.from)) return e;
  if (host::Error e = to_pose(o.to, "--to", req.to)) return e;
  if (host::Error e = controlled_split(robot, o.controlled, req.controlled)) return e;
  for (const auto& [name, pose] : {std::pair{"--from", o.from}, std::pair{"--to", o.to}})
    for (const std::string& w : free_value_warnings(req.controlled, name, pose))
      std::fprintf(stderr, "warning: %s\n", w.c_str());
  limits.n = robot.n;
  limits.period = 1.0 / o.rate;
  for (int i = 0; i < robot.n; ++i) limits.cable[i] = bus::WinchLimits{o.max_speed, o.max_accel};
  if (!(o.t_max > o.t_min)) return invalid("--T-min must be below --T-max");
  for (double a : o.alphas)
    if (!(a > 0.0 && a <= 0.5)) return invalid(fmt::format("--alpha: {} is outside (0, 0.5]", a));
  req.frequency_angle_law = AngleLaw::kHoldMean;
  req.control_period = 1.0 / o.rate;
  req.hold_time = o.hold;
  req.min_tension = o.min_tension;
  return host::Error::ok();
}

// The families: unshaped, and each shaper kind (band and EI at each tolerance), or the unknown name.
host::Error make_families(const TuneOptions& o, std::vector<Family>& families) {
  for (double alpha : o.alphas)
    for (double jt : o.jerk_times) {
      if (o.unshaped) families.push_back(Family{LawKind::kStandard, ShaperKind::kMulti, 0.05, alpha, jt});
      for (const std::string& name : o.shapers) {
        ShaperKind k;
        if (!parse_shaper_kind(name.c_str(), k))
          return invalid("--shapers: unknown kind '" + name + "' (" + shaper_kind_list() + ")");
        const bool tolerant = k == ShaperKind::kBand || k == ShaperKind::kEi;
        for (double tol : tolerant ? o.tolerances : std::vector<double>{0.05})
          for (double zeta : o.dampings) families.push_back(Family{LawKind::kShaped, k, tol, alpha, jt, zeta});
      }
    }
  return host::Error::ok();
}

// What the search found: every judged candidate, the best, the accepted ones by duration and the
// Pareto front (indices into `all`).
struct TuneResult {
  std::vector<Candidate> all;
  int best = -1;
  std::vector<int> accepted, front;
};

// The search: each family over the geometric grid of T, then every boundary of the grid refined.
std::vector<Candidate> search(const TuneOptions& o, const std::vector<Family>& families,
                              const std::function<Candidate(size_t, double)>& judge_one) {
  std::vector<double> Ts;
  for (int k = 0; k < o.t_steps; ++k) Ts.push_back(o.t_min * std::pow(o.t_max / o.t_min, k / (o.t_steps - 1.0)));
  struct Job {
    size_t family;
    double T;
  };
  std::vector<Job> jobs;
  for (size_t f = 0; f < families.size(); ++f)
    for (double T : Ts) jobs.push_back({f, T});
  const std::function<Candidate(const Job&)> run_job = [&](const Job& j) { return judge_one(j.family, j.T); };
  std::vector<Candidate> all = judge_all(jobs, run_job, o.jobs);

  // Refinement: the residual is not monotone in T (a trapezoid's zeros sweep over the modes), so every
  // place on a family's grid where a T that fails is followed by one that meets the bounds is a
  // boundary; each is bisected (where a tension or the residual crosses its bound).
  auto meets = [&](const Candidate& c) { return c.meets() && c.residual <= o.max_residual; };
  struct Bracket {
    size_t family;
    double fails, holds;
  };
  std::vector<Bracket> brackets;
  for (size_t f = 0; f < families.size(); ++f)
    for (size_t k = 1; k < Ts.size(); ++k)
      if (meets(all[f * Ts.size() + k]) && !meets(all[f * Ts.size() + k - 1]))
        brackets.push_back({f, Ts[k - 1], Ts[k]});
  for (int round = 0; round < o.refine && !brackets.empty(); ++round) {
    std::vector<Job> mids;
    for (const Bracket& b : brackets) mids.push_back({b.family, 0.5 * (b.fails + b.holds)});
    const std::vector<Candidate> judged = judge_all(mids, run_job, o.jobs);
    for (size_t m = 0; m < mids.size(); ++m) {
      if (meets(judged[m]))
        brackets[m].holds = mids[m].T;
      else
        brackets[m].fails = mids[m].T;
      all.push_back(judged[m]);
    }
  }
  return all;
}

// The best: the shortest candidate that meets both constraints. The Pareto front: accepted
// candidates that no other beats in both duration and residual.
void pick_best_and_front(double max_residual, TuneResult& r) {
  const std::vector<Candidate>& all = r.all;
  for (size_t k = 0; k < all.size(); ++k)
    if (all[k].meets() && all[k].residual <= max_residual && (r.best < 0 || all[k].duration < all[r.best].duration))
      r.best = static_cast<int>(k);
  for (size_t k = 0; k < all.size(); ++k)
    if (all[k].meets()) r.accepted.push_back(static_cast<int>(k));
  std::sort(r.accepted.begin(), r.accepted.end(), [&](int a, int b) {
    return all[a].duration < all[b].duration ||
           (all[a].duration == all[b].duration && all[a].residual < all[b].residual);
  });
  double lowest_residual = 1e300;
  for (int k : r.accepted)
    if (all[k].residual < lowest_residual) {
      r.front.push_back(k);
      lowest_residual = all[k].residual;
    }
}

// The accepted candidates, the front and the bound as a PNG.
host::Error write_plot(const TuneOptions& o, const Robot& robot, const TuneResult& r) {
  const std::vector<Candidate>& all = r.all;
  PlotSpec spec;
  spec.title =
      fmt::format("{}: duration against residual of every accepted candidate ({} judged)", robot.name, all.size());
  spec.x_label = "duration T + dT [s]";
  spec.y_label = "largest peak |free coordinate - goal| after arrival [rad or m]";
  spec.log_y = true;
  PlotSeries cloud{"accepted candidates", {}, {}, false};
  cloud.points = true;
  for (int k : r.accepted) {
    cloud.x.push_back(all[k].duration);
    cloud.y.push_back(all[k].residual);
  }
  PlotSeries pareto{"Pareto front", {}, {}, false};
  for (int k : r.front) {
    pareto.x.push_back(all[k].duration);
    pareto.y.push_back(all[k].residual);
  }
  PlotSeries bound{fmt::format("--max-residual {:g}", o.max_residual), {}, {}, true};
  const double x0 = r.accepted.empty() ? 0.0 : all[r.accepted.front()].duration;
  const double x1 = r.accepted.empty() ? 1.0 : all[r.accepted.back()].duration;
  bound.x = {x0, x1};
  bound.y = {o.max_residual, o.max_residual};
  spec.series = {cloud, pareto, bound};
  return write_png_plot(o.plot, spec);
}

nlohmann::json candidate_json(const Candidate& c) {
  const bool shaped = c.family.kind != LawKind::kStandard;
  return nlohmann::json{{"law", shaped ? "is" : "std"},
                        {"shaper", shaped ? nlohmann::json(shaper_kind_name(c.family.shaper)) : nlohmann::json()},
                        {"tolerance", c.family.tolerance},
                        {"damping", c.family.zeta},
                        {"T", c.T},
                        {"alpha", c.family.alpha},
                        {"jerk_time", c.family.jerk_time},
                        {"duration", c.duration},
                        {"residual", c.residual},
                        {"min_tension", c.lowest},
                        {"peak_cable_speed", c.peak_speed},
                        {"peak_cable_accel", c.peak_accel}};
}

void print_json(const TuneOptions& o, const Robot& robot, const TuneResult& r) {
  const std::vector<Candidate>& all = r.all;
  nlohmann::json j;
  j["status"] = r.best >= 0 ? "ok" : status_name(Status::kRefused);
  if (r.best < 0)
    j["error"] =
        "no candidate keeps the tensions and the residual within bounds: relax --max-residual or raise --T-max";
  j["robot"] = robot.name;
  j["candidates"] = all.size();
  j["accepted"] = r.accepted.size();
  j["max_residual"] = o.max_residual;
  j["best"] = r.best >= 0 ? candidate_json(all[r.best]) : nlohmann::json();
  if (r.best >= 0) {
    const Candidate& b = all[r.best];
    j["best"]["plan_command"] = command_line(o, b, "cdpr plan");
    j["best"]["sim_command"] = o.controlled.empty() ? nlohmann::json(command_line(o, b, "cdpr-sim")) : nlohmann::json();
  }
  j["winch_limits"] = {{"max_cable_speed", o.max_speed}, {"max_cable_accel", o.max_accel}};
  j["residual_definition"] = kResidualDefinition;
  nlohmann::json jf = nlohmann::json::array();
  for (int k : r.front) jf.push_back(candidate_json(all[k]));
  j["pareto_front"] = jf;
  if (!o.plot.empty()) j["plot"] = o.plot;
  std::printf("%s\n", j.dump(2).c_str());
}

void print_text(const TuneOptions& o, const Robot& robot, const MoveRequest& req, const MoveAnalysis& analysis,
                const TuneResult& r) {
  const std::vector<Candidate>& all = r.all;
  std::printf(
      "robot %s; frequencies along the path [%.3f, %.3f] Hz; %zu candidates judged by the simulated internal "
      "dynamics (%s cables), %zu keep every tension above the minimum\n",
      robot.name, analysis.f_min, analysis.f_max, all.size(), req.elasticity.rigid() ? "rigid" : "elastic",
      r.accepted.size());
  if (r.best >= 0) {
    const Candidate& b = all[r.best];
    std::printf("shortest with residual <= %g: %.3f s (%s, T = %.3f s), residual %.4f (%s), lowest tension %.2f N\n",
                o.max_residual, b.duration, b.family.label().c_str(), b.T, b.residual, kResidualDefinition, b.lowest);
    std::printf(
        "  peak cable speed %.3f m/s, acceleration %.2f m/s^2 (limits %g m/s, %g m/s^2: --max-cable-speed, "
        "--max-cable-accel, the programs' check)\n",
        b.peak_speed, b.peak_accel, o.max_speed, o.max_accel);
    std::printf("  as a plan:  %s\n", command_line(o, b, "cdpr plan").c_str());
    if (o.controlled.empty()) std::printf("  to run it:  %s\n", command_line(o, b, "cdpr-sim").c_str());
  } else {
    std::printf("no candidate keeps the residual below %g: relax --max-residual or raise --T-max\n", o.max_residual);
  }
  std::printf("\nPareto front (no other accepted candidate is both shorter and calmer):\n");
  std::printf("  %9s  %9s  %-34s %8s  %8s\n", "duration", "residual", "law", "T", "min tens");
  for (int k : r.front)
    std::printf("  %8.3f s  %9.4f  %-34s %6.3f s  %6.2f N\n", all[k].duration, all[k].residual,
                all[k].family.label().c_str(), all[k].T, all[k].lowest);
  if (!o.plot.empty()) std::printf("\nplot written to %s\n", o.plot.c_str());
}

int run(const TuneOptions& o) {
  Robot robot;
  MoveRequest req;
  control::SetpointLimits limits;
  if (const host::Error e = prepare(o, robot, req, limits)) return fail(o.out, e);
  MoveAnalysis analysis;
  PlanReport analysed;
  if (const Status st = analyse_move(robot, req, analysis, analysed); st != Status::kOk)
    return fail(o.out, st,
                st == Status::kUnstableZeroDynamics
                    ? controlled_point_text(robot, req.controlled, analysed, req.point_choice)
                    : "planning (an end or the path)");
  if (analysed.point != ControlledPoint::kOrigin && !o.out.json)
    std::printf("%s\n", controlled_point_text(robot, req.controlled, analysed, req.point_choice).c_str());
  std::vector<Family> families;
  if (const host::Error e = make_families(o, families)) return fail(o.out, e);
  TuneResult result;
  result.all =
      search(o, families, [&](size_t f, double T) { return judge(robot, limits, req, analysis, families[f], T); });
  pick_best_and_front(o.max_residual, result);
  if (!o.plot.empty())
    if (const host::Error e = write_plot(o, robot, result)) return fail(o.out, e);
  if (o.out.json)
    print_json(o, robot, result);
  else
    print_text(o, robot, req, analysis, result);
  return host::exit_status(result.best >= 0 ? Status::kOk : Status::kRefused);
}

}  // namespace

void add_tune_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<TuneOptions>();
  CLI::App* cmd =
      app.add_subcommand("tune", "search the shortest move within a residual bound and the tension minimum");
  cmd->add_option("--robot", o->robot, "robot file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--from", o->from, "start pose x y z e1 e2 e3 (controlled coordinates)")->expected(6)->required();
  cmd->add_option("--to", o->to, "goal pose x y z e1 e2 e3")->expected(6)->required();
  cmd->add_option("--controlled", o->controlled, "controlled coordinates (default per n)")
      ->expected(2, 5)
      ->type_name("C1 .. Cn");
  host::add_winch_limit_options(*cmd, o->max_speed, o->max_accel, ", checked as the programs check it");
  cmd->add_option("--max-residual", o->max_residual,
                  "largest residual of any free coordinate (rad or m): its peak |value - goal value| after arrival")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--min-tension", o->min_tension,
                  "every predicted tension above this (N; plus the elastic model's margin)")
      ->capture_default_str();
  cmd->add_option("--T-min", o->t_min, "shortest trapezoid duration searched (s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--T-max", o->t_max, "longest trapezoid duration searched (s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--T-steps", o->t_steps, "coarse grid points of T")->check(CLI::Range(2, 200))->capture_default_str();
  cmd->add_option("--refine", o->refine, "bisection rounds of the shortest feasible T per family")
      ->check(CLI::Range(0, 30))
      ->capture_default_str();
  cmd->add_option("--alpha", o->alphas, "acceleration fractions searched")->expected(1, 16)->type_name("A1 .. Ak");
  cmd->add_option("--jerk-time", o->jerk_times, "jerk times searched (s)")->expected(1, 8)->type_name("J1 .. Jk");
  cmd->add_option("--shapers", o->shapers, "shaper kinds searched (" + shaper_kind_list() + ")")
      ->expected(0, 9)
      ->type_name("K1 .. Kk");
  cmd->add_option("--tolerances", o->tolerances, "tolerances searched for the band and EI shapers")
      ->expected(1, 8)
      ->type_name("V1 .. Vk");
  cmd->add_option("--dampings", o->dampings, "damping ratios the shapers are designed for")
      ->expected(1, 8)
      ->type_name("Z1 .. Zk")
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_flag("!--no-unshaped", o->unshaped, "leave the unshaped trapezoid out of the search");
  cmd->add_option("--rate", o->rate, "control rate (Hz)")->check(CLI::Range(10.0, 100000.0))->capture_default_str();
  cmd->add_option("--hold", o->hold, "seconds simulated after arrival (the residual window)")
      ->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  cmd->add_flag("--rigid-cables", o->rigid_cables, "judge tensions with rigid cables (the paper's model)");
  cmd->add_option("--jobs", o->jobs, "threads judging candidates (0: every core)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  cmd->add_option("--plot", o->plot, "PNG: duration against residual, the Pareto front");
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace cdpr::cli
