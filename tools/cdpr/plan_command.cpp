// cdpr plan: the move from one pose to another with the laws of the paper's Section VI (STD_T,
// STD_T-IS, STD_{T+ΔT}), each simulated through the internal dynamics: residual oscillation of the
// free coordinates after arrival, the minimum predicted tension per cable, CSV and a plot of the
// free coordinates over time (the analogue of Fig. 7).
#include <cstdio>
#include <algorithm>
#include <sstream>
#include <memory>

#include <fmt/format.h>

#include "cdpr/host/app/winch_limit_options.hpp"
#include "cdpr/host/io/atomic_file.hpp"
#include "cdpr/motion/planner.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "gnuplot_plot.hpp"

namespace cdpr::cli {
namespace {

struct PlanOptions {
  std::vector<std::string> cables;  // --cables: the attached subset
  std::string robot;
  std::vector<double> from, to;
  std::vector<std::string> controlled, laws{"std", "is", "std-long"};
  double T = 1.5, alpha = 0.2, zeta = 0.0, v_tol = 0.05, rate = host::kDefaultControlRate, hold = 2.0,
         min_tension = 1.0;
  double jerk_time = 0.0;
  double disagreement = 3.0;  // warn when the linear bound and the simulation disagree by more
  double ea = -1.0;           // < 0: the robot file's (its sim section, else the plant's default)
  bool rigid_cables = false;
  std::vector<double> v_max, a_max;
  std::string shaper = "multi", freq_angle_law = "mean", csv, plot;
  bool keep_point = false;  // --keep-point: refuse rather than prescribe another point than P
  Output out;
};

struct LawRun {
  std::string name;
  Plan plan;
  PlanReport report;
  TensionPrediction prediction;
  Status status = Status::kOk;
  std::vector<Setpoint> trace;  // every 10 ms
};

// Keeps one setpoint every `every` seconds of a dry run.
class Trace final : public SetpointObserver {
 public:
  Trace(std::vector<Setpoint>& out, double every) : out_(out), every_(every) {}
  Status observe(const Setpoint& s) override {
    if (s.t + 1e-9 >= next_) {
      out_.push_back(s);
      while (next_ <= s.t + 1e-9) next_ += every_;  // one row per setpoint, even when the period is longer
    }
    return Status::kOk;
  }

 private:
  std::vector<Setpoint>& out_;
  double every_, next_ = 0.0;
};

const char* law_title(const std::string& law);

const char* unit_of(int coordinate) {
  return coordinate < 3 ? "m" : "rad";
}

// The laws compared by what the simulated internal dynamics leave after arrival: per law the largest
// over the free coordinates of its residual relative to the largest any law leaves there (unit-free,
// so metres and radians compare), and the recommendation: the accepted law with the smallest (the
// shorter on a tie within 1 %).
struct Comparison {
  std::vector<double> size;  // per law
  int recommended = -1;
  std::string why;
  std::vector<std::string> warnings;
};

Comparison compare_laws(const std::vector<LawRun>& runs, double disagreement) {
  Comparison c;
  const int lambda = runs.empty() ? 0 : static_cast<int>(runs.front().prediction.residual_amplitude.size());
  std::vector<double> largest(lambda, 0.0);
  for (const LawRun& r : runs)
    for (int j = 0; j < lambda; ++j) largest[j] = std::max(largest[j], r.prediction.residual_amplitude[j]);
  for (const LawRun& r : runs) {
    double size = 0.0;
    for (int j = 0; j < lambda; ++j)
      if (largest[j] > 0.0) size = std::max(size, r.prediction.residual_amplitude[j] / largest[j]);
    c.size.push_back(size);
  }
  for (size_t k = 0; k < runs.size(); ++k) {
    if (runs[k].status != Status::kOk) continue;
    if (c.recommended < 0) {
      c.recommended = static_cast<int>(k);
      continue;
    }
    const double a = c.size[k], b = c.size[c.recommended];
    const bool tie = std::fabs(a - b) <= 0.01 * std::max(a, b);
    if ((!tie && a < b) || (tie && runs[k].plan.motion.duration() < runs[c.recommended].plan.motion.duration()))
      c.recommended = static_cast<int>(k);
  }
  if (c.recommended < 0) {
    c.why = "every law is refused";
  } else {
    const LawRun& best = runs[c.recommended];
    c.why =
        fmt::format("the smallest residual after arrival in the simulated internal dynamics among the accepted laws");
    for (size_t k = 0; k < runs.size(); ++k) {
      if (static_cast<int>(k) == c.recommended || runs[k].status != Status::kOk || !(c.size[c.recommended] > 0.0))
        continue;
      c.why += fmt::format("; {} leaves {:.1f}x as much{}", law_title(runs[k].name), c.size[k] / c.size[c.recommended],
                           std::fabs(runs[k].plan.motion.duration() - best.plan.motion.duration()) < 1e-9
                               ? " in the same time"
                               : fmt::format(" in {:.3f} s against {:.3f} s", runs[k].plan.motion.duration(),
                                             best.plan.motion.duration()));
    }
  }
  // The linear bound (one undamped mode, frequencies swept over the path's range, linear dynamics)
  // ranks laws too; say when it ranks two of them differently from the simulation.
  for (size_t a = 0; a < runs.size(); ++a)
    for (size_t b = a + 1; b < runs.size(); ++b) {
      const double bound_a = runs[a].report.predicted_residual, bound_b = runs[b].report.predicted_residual;
      if (!(bound_a > 0.0 && bound_b > 0.0 && c.size[a] > 0.0 && c.size[b] > 0.0)) continue;
      const double by_bound = bound_a / bound_b, by_simulation = c.size[a] / c.size[b];
      const double factor = std::max(by_bound / by_simulation, by_simulation / by_bound);
      if (factor > disagreement)
        c.warnings.push_back(fmt::format(
            "the linear bound says {} leaves {:.2f}x the residual of {}, the simulated dynamics {:.2f}x: they disagree "
            "by {:.1f}x (the bound is a single-mode linear estimate; the recommendation follows the simulation)",
            law_title(runs[a].name), by_bound, law_title(runs[b].name), by_simulation, factor));
    }
  return c;
}

const char* law_title(const std::string& law) {
  return law == "std" ? "STD_T" : law == "is" ? "STD_T-IS" : "STD_{T+dT}";
}

// Why a law is refused, in words ("" when it is not): a diverged prediction names the coordinate and
// the time instead of the numbers it left.
std::string refusal_text(const Robot& robot, const LawRun& r) {
  if (r.status == Status::kOk) return "";
  if (r.status == Status::kDiverged && r.prediction.diverged_coordinate >= 0)
    return fmt::format(
        "the predicted motion diverged: free coordinate {} ran away at t = {:.3f} s (no tension or residual "
        "of it is a number to trust)",
        coordinate_name(r.prediction.diverged_coordinate), r.prediction.diverged_time);
  if (r.status == Status::kSlackCable && r.prediction.worst_cable >= 0)
    return fmt::format("predicted tension below the minimum: cable {} at t = {:.3f} s",
                       robot.cables[r.prediction.worst_cable].name, r.prediction.worst_time);
  return status_message(r.status);
}

nlohmann::json zero_dynamics_json(const ZeroDynamicsAlongPath& z) {
  nlohmann::json eig = nlohmann::json::array();
  for (int i = 0; i < z.worst.lambda; ++i) eig.push_back({z.worst.real[i], z.worst.imaginary[i]});
  return {
      {"checked", z.checked},
      {"stable", z.stable},
      {"worst_s", z.worst_s},
      {"eigenvalues", eig},
      {"growth_rate", z.worst.growth_rate < 1e300 ? nlohmann::json(z.worst.growth_rate) : nlohmann::json("singular")}};
}

nlohmann::json controlled_point_json(const PlanReport& r, const std::string& text) {
  const char* names[3] = {"origin", "centre_of_mass", "other"};
  return {{"point", names[static_cast<int>(r.point)]},
          {"offset", {r.controlled_point.x(), r.controlled_point.y(), r.controlled_point.z()}},
          {"origin_zero_dynamics", zero_dynamics_json(r.origin_zero_dynamics)},
          {"zero_dynamics", zero_dynamics_json(r.zero_dynamics)},
          {"text", text}};
}

// Whole or not at all (host/io: temporary name, fsync, rename); a write error names the file.
host::Error write_csv(const std::string& path, const Robot& robot, const std::vector<LawRun>& runs) {
  std::ostringstream csv;
  csv << "law,t,x,y,z,e1,e2,e3";
  for (int i = 0; i < robot.n; ++i) csv << ",l_" << robot.cables[i].name;
  for (int i = 0; i < robot.n; ++i) csv << ",tension_" << robot.cables[i].name;
  for (int i = 0; i < robot.n; ++i) csv << ",rigid_tension_" << robot.cables[i].name;
  csv << "\n";
  for (const LawRun& r : runs)
    for (const Setpoint& s : r.trace) {
      csv << r.name << fmt::format(",{:.3f}", s.t);
      for (int k = 0; k < 6; ++k) csv << fmt::format(",{:.9g}", s.pose[k]);
      for (int i = 0; i < robot.n; ++i) csv << fmt::format(",{:.9g}", s.lengths[i]);
      // The tensions the law is judged by (elastic unless --rigid-cables), then the rigid ones.
      const VecN<double>& judged = s.elastic_tensions.size() == robot.n ? s.elastic_tensions : s.tensions;
      for (int i = 0; i < robot.n; ++i) csv << fmt::format(",{:.6g}", judged[i]);
      for (int i = 0; i < robot.n; ++i) csv << fmt::format(",{:.6g}", s.tensions[i]);
      csv << "\n";
    }
  return host::write_file_atomic(path, csv.str());
}

host::Error write_plot(const PlanOptions& o, const Robot& robot, const std::vector<LawRun>& runs) {
  const int lambda = 6 - robot.n;
  // One panel per free coordinate (every law, its arrival marked), then one of the tensions per law
  // (every cable, the minimum as a line): what a person checks before running a move.
  const char* colors[] = {"rgb '#1b9e77'", "rgb '#d95f02'", "rgb '#7570b3'", "rgb '#e7298a'", "rgb '#66a61e'"};
  std::vector<PlotSpec> panels;
  for (int j = 0; j < lambda; ++j) {
    const int c = runs.front().plan.controlled.free_at(j);
    PlotSpec p;
    p.title = fmt::format("free coordinate {}", coordinate_name(c));
    p.x_label = "t [s]";
    p.y_label = fmt::format("{} [{}]", coordinate_name(c), unit_of(c));
    for (size_t k = 0; k < runs.size(); ++k) {
      const LawRun& r = runs[k];
      PlotSeries series(fmt::format("{}{}", law_title(r.name), r.status == Status::kOk ? "" : " (refused)"), {}, {},
                        r.status != Status::kOk);
      series.color = colors[k % 5];
      for (const Setpoint& sp : r.trace) {
        series.x.push_back(sp.t);
        series.y.push_back(sp.pose[c]);
      }
      p.series.push_back(series);
      p.marks.push_back(
          VerticalMark{r.plan.motion.duration(), fmt::format("{} arrives", law_title(r.name)), colors[k % 5]});
    }
    panels.push_back(p);
  }
  for (size_t k = 0; k < runs.size(); ++k) {
    const LawRun& r = runs[k];
    PlotSpec p;
    p.title = fmt::format("{}: cable tensions ({} cables){}", law_title(r.name),
                          r.prediction.elastic ? "elastic" : "rigid", r.status == Status::kOk ? "" : ", refused");
    p.x_label = "t [s]";
    p.y_label = "tension [N]";
    for (int i = 0; i < robot.n; ++i) {
      PlotSeries series(fmt::format("cable {}", robot.cables[i].name), {}, {});
      series.color = colors[i % 5];
      for (const Setpoint& sp : r.trace) {
        const VecN<double>& judged = sp.elastic_tensions.size() == robot.n ? sp.elastic_tensions : sp.tensions;
        series.x.push_back(sp.t);
        series.y.push_back(judged[i]);
      }
      p.series.push_back(series);
    }
    if (!r.trace.empty()) {
      PlotSeries floor(fmt::format("required {:.2f} N", r.prediction.required), {r.trace.front().t, r.trace.back().t},
                       {r.prediction.required, r.prediction.required}, true);
      floor.color = "rgb 'red'";
      p.series.push_back(floor);
    }
    p.marks.push_back(VerticalMark{r.plan.motion.duration(), "arrival", "rgb 'gray30'"});
    panels.push_back(p);
  }
  const std::string title = fmt::format("{}: the move with T = {:.3g} s, alpha = {:.2g} (simulated internal dynamics)",
                                        robot.name, runs.front().plan.motion.law.T, o.alpha);
  return write_png_panels(o.plot, title, panels);
}

void print_json(const PlanOptions& o, const Robot& robot, const std::vector<LawRun>& runs, const Comparison& comparison,
                const PlanReport& analysed, const std::string& point, bool refused) {
  const int lambda = 6 - robot.n;
  nlohmann::json j;
  // Refused: the laws' common status (kSlackCable, kDiverged), or kRefused when they differ.
  std::string overall = status_name(runs.front().status);
  for (const LawRun& r : runs)
    if (r.status != runs.front().status) overall = status_name(Status::kRefused);
  j["status"] = refused ? overall : "ok";
  if (refused) j["error"] = "every law is refused (see laws[].status and laws[].error)";
  j["robot"] = robot.name;
  j["f_min"] = runs.front().report.f_min;
  j["f_max"] = runs.front().report.f_max;
  j["recommended"] = comparison.recommended >= 0 ? nlohmann::json(runs[comparison.recommended].name) : nlohmann::json();
  j["recommendation"] = comparison.why;
  j["warnings"] = comparison.warnings;
  nlohmann::json laws = nlohmann::json::array();
  for (const LawRun& r : runs) {
    nlohmann::json impulses = nlohmann::json::array();
    for (int i = 0; i < r.plan.motion.shaper.count; ++i)
      impulses.push_back({{"t", r.plan.motion.shaper.impulses[i].t}, {"a", r.plan.motion.shaper.impulses[i].a}});
    nlohmann::json free = nlohmann::json::array(), units = nlohmann::json::array();
    for (int k = 0; k < lambda; ++k) {
      free.push_back(coordinate_name(r.plan.controlled.free_at(k)));
      units.push_back(unit_of(r.plan.controlled.free_at(k)));
    }
    const bool numbers = r.status == Status::kOk || r.status == Status::kSlackCable;  // a diverged run has none
    laws.push_back(
        {{"law", r.name},
         {"status", status_name(r.status)},
         {"error", refusal_text(robot, r)},
         {"duration", r.plan.motion.duration()},
         {"T", r.plan.motion.law.T},
         {"alpha", r.plan.motion.law.alpha},
         {"jerk_time", r.plan.motion.jerk_time},
         {"impulses", impulses},
         {"free_coordinates", free},
         {"residual_units", units},
         {"shaper", r.name == "is" ? nlohmann::json(o.shaper) : nlohmann::json()},
         {"design_hz", {r.report.design_f_min, r.report.design_f_max}},
         {"residual_amplitude", numbers ? to_json_vector(r.prediction.residual_amplitude) : nlohmann::json()},
         {"residual_definition", kResidualDefinition},
         {"min_tension", numbers ? to_json_vector(r.prediction.min_tension) : nlohmann::json()},
         {"min_tension_time",
          std::vector<double>(r.prediction.min_tension_time, r.prediction.min_tension_time + robot.n)},
         {"tension_model", r.prediction.elastic ? "elastic" : "rigid"},
         {"required_tension", r.prediction.required},
         {"min_tension_rigid", numbers ? to_json_vector(r.prediction.rigid_min_tension) : nlohmann::json()},
         {"axial_hz", {r.prediction.axial_hz_min, r.prediction.axial_hz_max}},
         {"predicted_residual_ratio", r.report.predicted_residual},
         {"linear_bound", r.report.predicted_residual},
         {"simulated_residual_size", comparison.size[&r - runs.data()]}});
  }
  j["laws"] = laws;
  j["controlled_point"] = controlled_point_json(analysed, point);
  if (!o.plot.empty()) j["plot"] = o.plot;
  std::printf("%s\n", j.dump(2).c_str());
}

void print_text(const PlanOptions& o, const Robot& robot, const MoveRequest& req, const std::vector<LawRun>& runs,
                const Comparison& comparison, const std::string& point) {
  const int lambda = 6 - robot.n;
  std::printf("robot %s; frequencies along the path [%.3f, %.3f] Hz\n", robot.name, runs.front().report.f_min,
              runs.front().report.f_max);
  std::printf("%s\n", point.c_str());
  if (req.elasticity.rigid())
    std::printf("tensions predicted with rigid cables (the paper's model; --rigid-cables)\n");
  else
    std::printf(
        "tensions predicted with elastic cables: EA %.3g N, damping ratio %.3g; axial modes %.1f-%.1f Hz along the "
        "move;\n"
        "a law is accepted when its minimum clears %.2f N (--min-tension) + %.2f N (the elastic model's margin)\n",
        req.elasticity.ea, req.elasticity.damping, runs.front().prediction.axial_hz_min,
        runs.front().prediction.axial_hz_max, o.min_tension, req.elasticity.margin);
  for (const LawRun& r : runs) {
    const bool numbers = r.status == Status::kOk || r.status == Status::kSlackCable;  // a diverged run has none
    std::printf("\n%-11s duration %.3f s (T = %.3f s, alpha = %.2f, %d impulse%s%s)%s\n", law_title(r.name),
                r.plan.motion.duration(), r.plan.motion.law.T, r.plan.motion.law.alpha, r.plan.motion.shaper.count,
                r.plan.motion.shaper.count == 1 ? "" : "s",
                r.plan.motion.jerk_time > 0 ? fmt::format(", jerk time {:.3f} s", r.plan.motion.jerk_time).c_str() : "",
                r.status == Status::kOk ? "" : ("  REFUSED: " + refusal_text(robot, r)).c_str());
    if (r.plan.motion.shaper.count > 1) {
      std::printf(
          "  shaper %s designed for %.3f-%.3f Hz (the path's free-motion frequencies and the controlled point's "
          "internal dynamics); impulses (t s, A):",
          o.shaper.c_str(), r.report.design_f_min, r.report.design_f_max);
      for (int i = 0; i < r.plan.motion.shaper.count; ++i)
        std::printf(" (%.4f, %.4f)", r.plan.motion.shaper.impulses[i].t, r.plan.motion.shaper.impulses[i].a);
      std::printf("\n");
    }
    if (!numbers) continue;
    std::printf("  residual after arrival (simulated internal dynamics; %s):", kResidualDefinition);
    for (int j = 0; j < lambda; ++j) {
      const int c = r.plan.controlled.free_at(j);
      std::printf("  %s %.4f %s", coordinate_name(c), r.prediction.residual_amplitude[j], unit_of(c));
    }
    std::printf("\n  linear single-mode bound on the residual, relative to a step: %.3f", r.report.predicted_residual);
    std::printf("\n  minimum predicted tension%s:", r.prediction.elastic ? " (elastic cables)" : "");
    for (int i = 0; i < robot.n; ++i)
      std::printf("  %s %.2f N (t %.2f s)", robot.cables[i].name, r.prediction.min_tension[i],
                  r.prediction.min_tension_time[i]);
    if (r.prediction.elastic) {
      std::printf("\n  with rigid cables it would be:");
      for (int i = 0; i < robot.n; ++i)
        std::printf("  %s %.2f N", robot.cables[i].name, r.prediction.rigid_min_tension[i]);
    }
    std::printf("\n");
    if (r.status == Status::kSlackCable)
      std::printf("  refused before any motion: cable %s would drop to %.2f N at t = %.3f s (required: %.2f N%s)\n",
                  robot.cables[r.prediction.worst_cable].name, r.prediction.min_tension[r.prediction.worst_cable],
                  r.prediction.worst_time, r.prediction.required,
                  r.prediction.elastic ? ", the minimum plus the elastic model's margin" : "");
  }
  std::printf("\nrecommended: %s (%s)\n",
              comparison.recommended >= 0 ? law_title(runs[comparison.recommended].name) : "none",
              comparison.why.c_str());
  for (const std::string& w : comparison.warnings) std::printf("warning: %s\n", w.c_str());
  if (!o.plot.empty()) std::printf("\nplot written to %s\n", o.plot.c_str());
}

// Why the analysis failed, in words: the zero dynamics, or at an end the cable that goes slack and
// how far the nearest taut pose is (or that the goal is above the pulleys).
std::string analysis_failure(const Robot& robot, const MoveRequest& req, const PlanReport& analysed, Status st) {
  if (st == Status::kUnstableZeroDynamics)
    return controlled_point_text(robot, req.controlled, analysed, req.point_choice);
  const char* where[3] = {"the start pose", "the goal pose", "the path"};
  std::string text = fmt::format("planning ({})", analysed.failed_end >= 0 ? where[analysed.failed_end] : "the move");
  if (st == Status::kSlackCable && (analysed.failed_end == 0 || analysed.failed_end == 1)) {
    const Vec6<double>& pose = analysed.failed_end == 0 ? req.from : req.to;
    EquilibriumAnalysis eq;
    if (analyse_at_controlled(robot, req.controlled, pose, AnalysisOptions{}, eq) == Status::kSlackCable &&
        eq.slack_cable >= 0)
      text += fmt::format(": cable {} would go slack (its tension would have to be {:.2f} N there); {}",
                          robot.cables[eq.slack_cable].name, eq.tensions[eq.slack_cable],
                          slack_hint(robot, req.controlled, pose, eq));
  }
  return text;
}

// The request from the options, or why not.
host::Error prepare(const PlanOptions& o, Robot& robot, MoveRequest& req) {
  if (host::Error e = load_robot(o.robot, robot, &req.elasticity)) return e;
  if (host::Error e = apply_cables(robot, o.cables)) return e;
  if (o.ea >= 0.0) req.elasticity.ea = o.ea;
  if (o.rigid_cables) req.elasticity.ea = 0.0;
  if (validate_elasticity(req.elasticity) != Status::kOk)
    return invalid("--ea: the cables' axial stiffness E*A must be a positive number (N)");
  if (host::Error e = to_pose(o.from, "--from", req.from)) return e;
  if (host::Error e = to_pose(o.to, "--to", req.to)) return e;
  if (host::Error e = controlled_split(robot, o.controlled, req.controlled)) return e;
  if (!(o.alpha > 0.0 && o.alpha <= 0.5))
    return invalid(
        fmt::format("--alpha {:g} is outside (0, 0.5]: the acceleration and deceleration "
                    "phases each take alpha T",
                    o.alpha));
  if (!(o.T > 0.0)) return invalid(fmt::format("--T {:g}: the duration must be positive", o.T));
  req.T = o.T;
  req.alpha = o.alpha;
  req.jerk_time = o.jerk_time;
  if (!o.v_max.empty() || !o.a_max.empty()) {
    if (static_cast<int>(o.v_max.size()) != robot.n || static_cast<int>(o.a_max.size()) != robot.n)
      return invalid(fmt::format("--vmax and --amax need n = {} values each", robot.n));
    req.use_limits = true;
    for (int k = 0; k < robot.n; ++k) {
      req.v_max[k] = o.v_max[k];
      req.a_max[k] = o.a_max[k];
    }
  }
  if (!parse_shaper_kind(o.shaper.c_str(), req.shaper))
    return invalid("--shaper: unknown kind '" + o.shaper + "' (" + shaper_kind_list() + ")");
  req.zeta = o.zeta;
  req.v_tol = o.v_tol;
  req.frequency_angle_law = o.freq_angle_law == "linear" ? AngleLaw::kLinear : AngleLaw::kHoldMean;
  req.control_period = 1.0 / o.rate;
  req.hold_time = o.hold;
  req.min_tension = o.min_tension;
  req.point_choice = o.keep_point ? PointChoice::kAsGiven : PointChoice::kStable;
  return host::Error::ok();
}

// One dry run per law: it predicts the tensions and the residual, and the trace is recorded as it
// goes (also for a law it refuses: the curve a person wants to see).
host::Error run_laws(const PlanOptions& o, const Robot& robot, MoveRequest& req, const MoveAnalysis& analysis,
                     std::vector<LawRun>& runs) {
  for (const std::string& law : o.laws) {
    LawRun r;
    r.name = law;
    req.kind = law == "std" ? LawKind::kStandard : law == "is" ? LawKind::kShaped : LawKind::kStandardLong;
    const Status st = plan_law(req, analysis, r.plan, r.report);
    if (st != Status::kOk) return status_error(st, fmt::format("planning {} (the law)", law));
    r.plan.stream_tensions = true;
    Trace trace(r.trace, 0.01);
    auto gen = std::make_unique<SetpointGenerator>();
    r.status = gen->check_and_arm(robot, r.plan, &r.prediction, &trace);
    runs.push_back(std::move(r));
  }
  return host::Error::ok();
}

int run(const PlanOptions& o) {
  Robot robot;
  MoveRequest req;
  if (const host::Error e = prepare(o, robot, req)) return fail(o.out, e);
  for (const auto& [name, pose] : {std::pair{"--from", o.from}, std::pair{"--to", o.to}})
    for (const std::string& w : free_value_warnings(req.controlled, name, pose))
      std::fprintf(stderr, "warning: %s\n", w.c_str());
  // A goal whose controlled coordinates are the start's is no move: say so rather than plan one.
  if (null_move(req.from, req.to, req.controlled)) {
    const std::string what = "nothing to do: the goal's controlled coordinates are the start's";
    if (o.out.json) {
      std::printf("%s\n", nlohmann::json{{"status", "ok"},
                                         {"robot", robot.name},
                                         {"laws", nlohmann::json::array()},
                                         {"recommended", nullptr},
                                         {"recommendation", what},
                                         {"warnings", nlohmann::json::array()}}
                              .dump(2)
                              .c_str());
    } else {
      std::printf("%s\n", what.c_str());
    }
    return 0;
  }
  // The expensive part (both equilibria, the frequencies and zero dynamics along the path) once.
  MoveAnalysis analysis;
  PlanReport analysed;
  const Status st = analyse_move(robot, req, analysis, analysed);
  if (st != Status::kOk) return fail(o.out, st, analysis_failure(robot, req, analysed, st));
  std::vector<LawRun> runs;
  if (const host::Error e = run_laws(o, robot, req, analysis, runs)) return fail(o.out, e);
  if (!o.csv.empty())
    if (const host::Error e = write_csv(o.csv, robot, runs)) return fail(o.out, e);
  if (!o.plot.empty())
    if (const host::Error e = write_plot(o, robot, runs)) return fail(o.out, e);
  // A refused law is a result of the comparison; the command fails only when nothing is executable.
  bool refused = true;
  for (const LawRun& r : runs) refused = refused && r.status != Status::kOk;
  const Comparison comparison = compare_laws(runs, o.disagreement);
  const std::string point = controlled_point_text(robot, req.controlled, analysed, req.point_choice);
  if (o.out.json)
    print_json(o, robot, runs, comparison, analysed, point, refused);
  else
    print_text(o, robot, req, runs, comparison, point);
  return host::exit_status(refused ? Status::kRefused : Status::kOk);
}

}  // namespace

void add_plan_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "plan and simulate a move with the laws of Section VI");
  add_cables_option(cmd, o->cables);
  cmd->add_option("--robot", o->robot, "robot file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--from", o->from, "start pose x y z e1 e2 e3 (controlled coordinates)")->expected(6)->required();
  cmd->add_option("--to", o->to, "goal pose x y z e1 e2 e3")->expected(6)->required();
  cmd->add_option("--controlled", o->controlled, "controlled coordinates (default per n)")
      ->expected(1, 5)
      ->type_name("C1 .. Cn");
  cmd->add_option("--law", o->laws, "std, is, std-long (default: all three)")
      ->check(CLI::IsMember({"std", "is", "std-long"}))
      ->expected(1, 3);
  auto* T_opt = cmd->add_option("--T", o->T, "trapezoid duration T (s)")->capture_default_str();
  auto* alpha_opt = cmd->add_option("--alpha", o->alpha, "acceleration fraction alpha (0, 0.5]")->capture_default_str();
  cmd->add_option("--jerk-time", o->jerk_time,
                  "jerk-limited base law for every law: each acceleration step becomes a ramp of this length (s; 1/f "
                  "nulls the ringing at f)")
      ->check(CLI::Range(0.0, 10.0));
  // The law is either given (--T, --alpha) or timed from limits (--vmax, --amax): not both.
  cmd->add_option("--vmax", o->v_max, "velocity limits of the controlled coordinates (instead of --T, --alpha)")
      ->expected(1, 5)
      ->type_name("V1 .. Vn")
      ->excludes(T_opt)
      ->excludes(alpha_opt);
  cmd->add_option("--amax", o->a_max, "acceleration limits of the controlled coordinates (with --vmax)")
      ->expected(1, 5)
      ->type_name("A1 .. An")
      ->excludes(T_opt)
      ->excludes(alpha_opt);
  cmd->add_option("--shaper", o->shaper, "shaper: " + shaper_kind_list() + " (multi: eq. 69-70)")
      ->capture_default_str()
      ->check(CLI::IsMember(shaper_kind_names()));
  cmd->add_option("--damping", o->zeta, "damping ratio for the shaper design")->capture_default_str();
  cmd->add_option("--tolerance", o->v_tol, "residual tolerance of band and EI shapers")->capture_default_str();
  cmd->add_option("--freq-angle-law", o->freq_angle_law,
                  "controlled angles while sampling frequencies: mean (as the paper) or linear")
      ->capture_default_str()
      ->check(CLI::IsMember({"mean", "linear"}));
  cmd->add_option("--rate", o->rate, "control rate (Hz)")->check(CLI::Range(10.0, 100000.0))->capture_default_str();
  cmd->add_option("--hold", o->hold, "seconds predicted after arrival with the lengths held")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  cmd->add_option("--min-tension", o->min_tension, "refuse a law whose predicted tension falls below this (N)")
      ->capture_default_str();
  cmd->add_option("--ea", o->ea,
                  "the cables' axial stiffness E*A for the tension prediction (N; default: the robot file's sim "
                  "section, else 1e5)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--rigid-cables", o->rigid_cables, "predict tensions with rigid cables (the paper's model)");
  cmd->add_option(
         "--disagreement", o->disagreement,
         "warn when the linear bound and the simulated dynamics compare two laws differently by more than this factor")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--csv", o->csv,
                  "write the simulated setpoints, every 10 ms (every control period when that is longer)");
  cmd->add_option("--plot", o->plot, "PNG plot of the free coordinates over time");
  cmd->add_flag(
      "--keep-point", o->keep_point,
      "prescribe P's motion even when its internal dynamics are unstable on the path (the move is then refused); "
      "by default the centre of mass or the nearest stable point is prescribed instead");
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace cdpr::cli
