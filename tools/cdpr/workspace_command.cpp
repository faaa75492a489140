// `cdpr workspace`: where the robot can be. Over a grid of the controlled position coordinates (x, y
// at each height z; x, z for two cables), the static equilibrium with the other controlled
// coordinates held (--angles): whether it exists with every cable above the tension margin and is
// stable, the lowest tension and the natural-frequency range there. A PNG map per height, JSON and a
// text map, so that a user chooses poses instead of guessing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "gnuplot_plot.hpp"

namespace cdpr::cli {
namespace {

struct WorkspaceOptions {
  std::string robot, plot;
  std::vector<double> x, y, z, angles;
  int grid = 31;
  double margin = 1.0;
  Output out;
};

struct Point {
  Vec6<double> pose = Vec6<double>::Zero();
  Status status = Status::kOk;
  bool stable = false, feasible = false;
  double min_tension = 0.0, f_min = 0.0, f_max = 0.0;
  int weakest = -1;
};

// Default ranges: the pulleys' horizontal bounding box (shrunk 5 % on each side), and three heights
// below the lowest pulley at 0.5, 0.9 and 1.3 times half the box's larger side.
void default_ranges(const Robot& robot, std::vector<double>& x, std::vector<double>& y, std::vector<double>& z) {
  Vec3<double> lo = robot.cables[0].d, hi = robot.cables[0].d;
  for (int i = 1; i < robot.n; ++i) {
    lo = lo.cwiseMin(robot.cables[i].d);
    hi = hi.cwiseMax(robot.cables[i].d);
  }
  const Vec3<double> shrink = 0.05 * (hi - lo);
  if (x.empty()) x = {lo.x() + shrink.x(), hi.x() - shrink.x()};
  if (y.empty()) y = {lo.y() + shrink.y(), hi.y() - shrink.y()};
  const double half = 0.5 * std::max(hi.x() - lo.x(), hi.y() - lo.y());
  if (z.empty()) {
    if (robot.n == 2) z = {lo.z() - 1.3 * half, lo.z() - 0.1 * half};  // the x-z plane's vertical range
    else z = {lo.z() - 0.5 * half, lo.z() - 0.9 * half, lo.z() - 1.3 * half};
  }
}

Point evaluate(const Robot& robot, const CoordinateSplit& split, const Vec6<double>& pose, const Vec6<double>& guess,
               double margin) {
  Point p;
  p.pose = pose;
  Vec6<double> start = guess;
  for (int k = 0; k < robot.n; ++k) start[split.dependent_at(k)] = pose[split.dependent_at(k)];
  EquilibriumAnalysis eq;
  p.status = analyse_at_controlled(robot, split, start, AnalysisOptions{}, eq);
  if (p.status == Status::kSlackCable) p.weakest = eq.slack_cable;
  if (p.status != Status::kOk) return p;
  p.pose = eq.pose;
  p.stable = eq.modal.stable;
  p.min_tension = eq.tensions.minCoeff();
  for (int i = 0; i < robot.n; ++i)
    if (eq.tensions[i] == p.min_tension) p.weakest = i;
  const int lambda = eq.modal.lambda;
  p.f_min = lambda > 0 ? eq.modal.frequencies_hz[0] : 0.0;
  p.f_max = lambda > 0 ? eq.modal.frequencies_hz[lambda - 1] : 0.0;
  p.feasible = p.stable && p.min_tension >= margin;
  return p;
}

int run(const WorkspaceOptions& o) {
  Robot robot;
  std::string error;
  if (!load_robot(o.robot, robot, error)) return fail(o.out, "kInvalidRobot", error);
  CoordinateSplit split;
  if (!controlled_split(robot, {}, split, error)) return fail(o.out, "kInvalidArgument", error);
  std::vector<double> xr = o.x, yr = o.y, zs = o.z;
  default_ranges(robot, xr, yr, zs);
  const bool plane = robot.n == 2;  // controlled x, z: one map over the x-z plane
  if (plane && zs.size() != 2)
    return fail(o.out, "kInvalidArgument", "--z: a 2-cable robot's map is over x and z: give the range ZMIN ZMAX");
  // The controlled angles beyond p (e3 for 4 cables, e2 e3 for 5), held.
  std::vector<int> held_angles;
  for (int k = 0; k < robot.n; ++k)
    if (split.dependent_at(k) >= 3) held_angles.push_back(split.dependent_at(k));
  if (!o.angles.empty() && o.angles.size() != held_angles.size())
    return fail(o.out, "kInvalidArgument",
                fmt::format("--angles: this robot holds {} controlled angle(s), got {}", held_angles.size(), o.angles.size()));
  for (double v : xr) if (!std::isfinite(v)) return fail(o.out, "kNotFinite", "--x");
  for (double v : yr) if (!std::isfinite(v)) return fail(o.out, "kNotFinite", "--y");
  for (double v : zs) if (!std::isfinite(v)) return fail(o.out, "kNotFinite", "--z");

  const int g = o.grid;
  auto at = [&](const std::vector<double>& range, int k) {
    return g == 1 ? range[0] : range[0] + (range[1] - range[0]) * k / (g - 1.0);
  };
  struct Slice {
    double z;  // the height (NaN for the x-z plane)
    std::vector<Point> points;  // row-major: second axis outer, x inner
  };
  std::vector<Slice> slices;
  const std::vector<double> heights = plane ? std::vector<double>{std::nan("")} : zs;
  for (double z : heights) {
    Slice s{z, {}};
    Vec6<double> guess = Vec6<double>::Zero();
    for (int j = 0; j < g; ++j) {
      // Warm start along each row from the last equilibrium found (the free coordinates move smoothly).
      for (int i = 0; i < g; ++i) {
        Vec6<double> pose = Vec6<double>::Zero();
        pose[0] = at(xr, i);
        if (plane) pose[2] = at(zs, j);
        else {
          pose[1] = at(yr, j);
          pose[2] = z;
        }
        for (size_t a = 0; a < held_angles.size(); ++a) pose[held_angles[a]] = o.angles.empty() ? 0.0 : o.angles[a];
        Point p = evaluate(robot, split, pose, guess, o.margin);
        if (p.status != Status::kOk) p = evaluate(robot, split, pose, Vec6<double>::Zero(), o.margin);
        if (p.status == Status::kOk) guess = p.pose;
        for (size_t a = 0; a < held_angles.size(); ++a) p.pose[held_angles[a]] = pose[held_angles[a]];
        s.points.push_back(p);
      }
    }
    slices.push_back(std::move(s));
  }

  const char* second = plane ? "z" : "y";
  if (!o.plot.empty()) {
    MapSpec spec;
    spec.title = fmt::format("{}: static workspace (every cable above {:.3g} N, stable); colour: lowest tension [N]",
                             robot.name, o.margin);
    spec.x_label = "x [m]";
    spec.y_label = fmt::format("{} [m]", second);
    for (const Slice& s : slices) {
      MapPanel panel;
      panel.title = plane ? std::string("x-z plane") : fmt::format("z = {:.3f} m", s.z);
      for (const Point& p : s.points) {
        const double a = p.pose[0], b = plane ? p.pose[2] : p.pose[1];
        if (p.feasible) panel.inside.push_back({a, b, p.min_tension});
        else panel.outside.push_back({a, b, 0.0});
      }
      spec.panels.push_back(panel);
    }
    if (!write_png_map(o.plot, spec, error)) return fail(o.out, "kPlotFailed", error);
  }

  int feasible_total = 0;
  for (const Slice& s : slices)
    for (const Point& p : s.points) feasible_total += p.feasible;
  if (o.out.json) {
    nlohmann::json j;
    j["status"] = "ok";
    j["robot"] = robot.name;
    j["tension_margin"] = o.margin;
    j["grid"] = g;
    j["feasible"] = feasible_total;
    nlohmann::json js = nlohmann::json::array();
    for (const Slice& s : slices) {
      nlohmann::json points = nlohmann::json::array();
      int feasible = 0;
      for (const Point& p : s.points) {
        feasible += p.feasible;
        nlohmann::json jp{{"pose", to_json(p.pose)}, {"status", status_name(p.status)}, {"feasible", p.feasible}};
        if (p.status == Status::kOk) {
          jp["stable"] = p.stable;
          jp["min_tension"] = p.min_tension;
          jp["frequencies_hz"] = {p.f_min, p.f_max};
        }
        if (p.weakest >= 0) jp["weakest_cable"] = robot.cables[p.weakest].name;
        points.push_back(jp);
      }
      js.push_back({{"z", plane ? nlohmann::json() : nlohmann::json(s.z)}, {"feasible", feasible}, {"points", points}});
    }
    j["slices"] = js;
    if (!o.plot.empty()) j["plot"] = o.plot;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("robot %s: static workspace on a %d x %d grid, x %.3f..%.3f m, %s %.3f..%.3f m%s\n", robot.name, g, g, xr[0],
              xr[1], second, plane ? zs[0] : yr[0], plane ? zs[1] : yr[1],
              held_angles.empty() ? "" : fmt::format(", controlled angles held at {}", o.angles.empty() ? "0" : "--angles").c_str());
  std::printf("feasible: an equilibrium with every cable above %.3g N (--tension-margin) that is stable\n", o.margin);
  std::printf("map: '#' feasible, '+' below the margin, 'u' unstable, '.' slack (no equilibrium with taut cables), "
              "'?' no equilibrium found\n");
  for (const Slice& s : slices) {
    int feasible = 0;
    double t_lo = 1e300, t_hi = -1e300, f_lo = 1e300, f_hi = 0.0;
    for (const Point& p : s.points) {
      if (!p.feasible) continue;
      ++feasible;
      t_lo = std::min(t_lo, p.min_tension);
      t_hi = std::max(t_hi, p.min_tension);
      f_lo = std::min(f_lo, p.f_min);
      f_hi = std::max(f_hi, p.f_max);
    }
    if (plane) std::printf("\nx-z plane: %d of %d points feasible", feasible, g * g);
    else std::printf("\nz = %.3f m: %d of %d points feasible", s.z, feasible, g * g);
    if (feasible > 0) std::printf("; lowest tension %.2f-%.2f N, frequencies %.3f-%.3f Hz", t_lo, t_hi, f_lo, f_hi);
    std::printf("\n");
    for (int j = g - 1; j >= 0; --j) {  // the second axis upwards
      std::string row = fmt::format("  {} {:7.3f} ", second, plane ? at(zs, j) : at(yr, j));
      for (int i = 0; i < g; ++i) {
        const Point& p = s.points[j * g + i];
        row += p.feasible ? '#'
               : p.status == Status::kOk ? (p.stable ? '+' : 'u')
               : p.status == Status::kSlackCable ? '.'
                                                  : '?';
      }
      std::printf("%s\n", row.c_str());
    }
    std::printf("  x from %.3f to %.3f m\n", xr[0], xr[1]);
  }
  if (!o.plot.empty()) std::printf("\nplot written to %s\n", o.plot.c_str());
  return 0;
}

}  // namespace

void add_workspace_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<WorkspaceOptions>();
  CLI::App* cmd = app.add_subcommand("workspace", "where the equilibrium exists, every cable above a margin, and is stable");
  cmd->add_option("--robot", o->robot, "robot file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--x", o->x, "x range (m; default: the pulleys' span)")->expected(2)->type_name("XMIN XMAX");
  cmd->add_option("--y", o->y, "y range (m; default: the pulleys' span)")->expected(2)->type_name("YMIN YMAX");
  cmd->add_option("--z", o->z, "heights, one map each (m; 2 cables: the range ZMIN ZMAX of the x-z map; default: "
                               "three below the pulleys)")
      ->expected(1, 16)->type_name("Z1 .. Zk");
  cmd->add_option("--angles", o->angles, "the controlled angles held (e3 for 4 cables, e2 e3 for 5; rad)")
      ->expected(1, 2)->type_name("A1 [A2]");
  cmd->add_option("--grid", o->grid, "points per axis")->check(CLI::Range(1, 201))->capture_default_str();
  cmd->add_option("--tension-margin", o->margin, "lowest tension a feasible pose keeps (N)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--plot", o->plot, "PNG: one map per height, coloured by the lowest tension");
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace cdpr::cli
