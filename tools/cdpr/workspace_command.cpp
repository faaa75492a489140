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
#include "cdpr/host/config/workspace_region.hpp"
#include "cdpr/kinematics/cable_lines.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "gnuplot_plot.hpp"

namespace cdpr::cli {
namespace {

struct WorkspaceOptions {
  std::string robot, plot;
  std::vector<double> x, y, z, angles;
  std::vector<std::string> controlled;
  int grid = 31;
  double margin = 1.0;
  bool search_angles = false;
  double angle_range = 0.6, angle_step = 0.1;  // rad: the held angles searched
  Output out;
};

struct Point {
  Vec6<double> pose = Vec6<double>::Zero();
  Status status = Status::kOk;
  bool stable = false, feasible = false;
  double min_tension = 0.0, f_min = 0.0, f_max = 0.0;
  int weakest = -1;
  CableConcurrency concurrency;  // on kSingular: the cable lines that meet in one point there
};

Point evaluate(const Robot& robot, const CoordinateSplit& split, const Vec6<double>& pose, const Vec6<double>& guess,
               double margin) {
  Point p;
  p.pose = pose;
  Vec6<double> start = guess;
  for (int k = 0; k < robot.n; ++k) start[split.dependent_at(k)] = pose[split.dependent_at(k)];
  EquilibriumAnalysis eq;
  p.status = analyse_at_controlled(robot, split, start, AnalysisOptions{}, eq);
  if (p.status == Status::kSlackCable) p.weakest = eq.slack_cable;
  PoseKinematics<double> kin;
  if (p.status == Status::kSingular && compute_pose_kinematics(robot, start, kin) == Status::kOk)
    cable_concurrency(kin, 0.01, p.concurrency);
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

struct Slice {
  double z;                   // the height (NaN for the x-z plane)
  std::vector<Point> points;  // row-major: second axis outer, x inner
};

// What the map is over: the grid, the controlled angles held (or searched), and the split.
struct Grid {
  CoordinateSplit split;
  std::vector<double> xr, yr, zs;
  std::vector<int> held_angles;                 // controlled angles beyond p
  std::vector<std::vector<double>> angle_sets;  // the held angles tried at each point (one set unless searched)
  bool plane = false;
  int g = 31;
  double at(const std::vector<double>& range, int k) const {
    return g == 1 ? range[0] : range[0] + (range[1] - range[0]) * k / (g - 1.0);
  }
};

host::Error write_map(const WorkspaceOptions& o, const Robot& robot, const Grid& grid,
                      const std::vector<Slice>& slices) {
  const char* second = grid.plane ? "z" : "y";
  MapSpec spec;
  spec.title = fmt::format("{}: static workspace (every cable above {:.3g} N, stable); colour: lowest tension [N]",
                           robot.name, o.margin);
  spec.x_label = "x [m]";
  spec.y_label = fmt::format("{} [m]", second);
  for (const Slice& s : slices) {
    MapPanel panel;
    panel.title = grid.plane ? std::string("x-z plane") : fmt::format("z = {:.3f} m", s.z);
    for (const Point& p : s.points) {
      const double a = p.pose[0], b = grid.plane ? p.pose[2] : p.pose[1];
      if (p.feasible)
        panel.inside.push_back({a, b, p.min_tension});
      else
        panel.outside.push_back({a, b, 0.0});
    }
    spec.panels.push_back(panel);
  }
  return write_png_map(o.plot, spec);
}

// Where the map is singular, why: the cable lines that meet in one point there.
std::string singular_diagnosis(const Robot& robot, const std::vector<Slice>& slices) {
  int singular = 0, total = 0, concurrent = 0;
  const Point* example = nullptr;
  for (const Slice& s : slices)
    for (const Point& p : s.points) {
      ++total;
      if (p.status != Status::kSingular) continue;
      ++singular;
      if (p.concurrency.count >= 4) {
        ++concurrent;
        if (!example) example = &p;
      }
    }
  if (singular == 0) return "";
  std::string t =
      fmt::format("{} of {} points are singular (the kinematic Jacobian loses rank there)", singular, total);
  if (!example) return t + ".";
  std::string names;
  for (int k = 0; k < example->concurrency.count; ++k)
    names += fmt::format("{}{}", k ? " " : "", robot.cables[example->concurrency.cables[k]].name);
  const Vec3<double>& m = example->concurrency.point;
  const Vec6<double>& q = example->pose;
  return t +
         fmt::format(
             ": at {} of them the lines of cables {} meet in one point (e.g. at the pose x {:.3f} y {:.3f} z {:.3f}, "
             "e1 "
             "{:.3f} e2 {:.3f} e3 {:.3f} they pass within 1 cm of ({:.3f}, {:.3f}, {:.3f}) m). Cables whose lines meet "
             "in "
             "a point carry only 3 of the 6 wrench directions, so 4 or more of them leave the platform's wrench out of "
             "reach: that is what an attachment layout that is a scaled copy of the pulley layout does at every level "
             "pose. Tilt the held angles (--search-angles finds where equilibria exist) or change the attachments.",
             concurrent, names, q[0], q[1], q[2], q[3], q[4], q[5], m.x(), m.y(), m.z());
}

void print_json(const WorkspaceOptions& o, const Robot& robot, const Grid& grid, const std::vector<Slice>& slices,
                const std::string& singular) {
  int feasible_total = 0;
  for (const Slice& s : slices)
    for (const Point& p : s.points) feasible_total += p.feasible;
  nlohmann::json j;
  j["status"] = "ok";
  j["robot"] = robot.name;
  j["tension_margin"] = o.margin;
  j["grid"] = grid.g;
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
      if (p.status == Status::kSingular && p.concurrency.count >= 4) {
        nlohmann::json names = nlohmann::json::array();
        for (int k = 0; k < p.concurrency.count; ++k) names.push_back(robot.cables[p.concurrency.cables[k]].name);
        jp["concurrent_cables"] = names;
      }
      points.push_back(jp);
    }
    js.push_back(
        {{"z", grid.plane ? nlohmann::json() : nlohmann::json(s.z)}, {"feasible", feasible}, {"points", points}});
  }
  j["slices"] = js;
  j["held_angles_searched"] = o.search_angles;
  j["singular"] = singular;
  if (!o.plot.empty()) j["plot"] = o.plot;
  std::printf("%s\n", j.dump(2).c_str());
}

void print_text(const WorkspaceOptions& o, const Robot& robot, const Grid& grid, const std::vector<Slice>& slices,
                const std::string& singular) {
  const char* second = grid.plane ? "z" : "y";
  std::printf(
      "robot %s: static workspace on a %d x %d grid, x %.3f..%.3f m, %s %.3f..%.3f m%s\n", robot.name, grid.g, grid.g,
      grid.xr[0], grid.xr[1], second, grid.plane ? grid.zs[0] : grid.yr[0], grid.plane ? grid.zs[1] : grid.yr[1],
      grid.held_angles.empty() ? ""
      : o.search_angles ? fmt::format(", controlled angles searched over +-{:g} rad in steps of {:g} (each point: the "
                                      "feasible angles with the highest lowest tension)",
                                      o.angle_range, o.angle_step)
                              .c_str()
                        : fmt::format(", controlled angles held at {}", o.angles.empty() ? "0" : "--angles").c_str());
  std::printf("feasible: an equilibrium with every cable above %.3g N (--tension-margin) that is stable\n", o.margin);
  std::printf(
      "map: '#' feasible, '+' below the margin, 'u' unstable, '.' slack (no equilibrium with taut cables), "
      "'s' singular, '?' no equilibrium found\n");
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
    if (grid.plane)
      std::printf("\nx-z plane: %d of %d points feasible", feasible, grid.g * grid.g);
    else
      std::printf("\nz = %.3f m: %d of %d points feasible", s.z, feasible, grid.g * grid.g);
    if (feasible > 0) std::printf("; lowest tension %.2f-%.2f N, frequencies %.3f-%.3f Hz", t_lo, t_hi, f_lo, f_hi);
    std::printf("\n");
    for (int j = grid.g - 1; j >= 0; --j) {  // the second axis upwards
      std::string row = fmt::format("  {} {:7.3f} ", second, grid.plane ? grid.at(grid.zs, j) : grid.at(grid.yr, j));
      for (int i = 0; i < grid.g; ++i) {
        const Point& p = s.points[j * grid.g + i];
        row += p.feasible                        ? '#'
               : p.status == Status::kOk         ? (p.stable ? '+' : 'u')
               : p.status == Status::kSlackCable ? '.'
               : p.status == Status::kSingular   ? 's'
                                                 : '?';
      }
      std::printf("%s\n", row.c_str());
    }
    std::printf("  x from %.3f to %.3f m\n", grid.xr[0], grid.xr[1]);
  }
  if (!singular.empty()) std::printf("\n%s\n", singular.c_str());
  if (!o.plot.empty()) std::printf("\nplot written to %s\n", o.plot.c_str());
}

// The grid of the options, or why not.
host::Error make_grid(const WorkspaceOptions& o, const Robot& robot, Grid& grid) {
  if (host::Error e = controlled_split(robot, o.controlled, grid.split)) return e;
  grid.xr = o.x;
  grid.yr = o.y;
  grid.zs = o.z;
  grid.g = o.grid;
  host::default_workspace_ranges(robot, grid.xr, grid.yr, grid.zs);
  grid.plane = robot.n == 2;  // controlled x, z: one map over the x-z plane
  if (grid.plane && grid.zs.size() != 2)
    return invalid("--z: a 2-cable robot's map is over x and z: give the range ZMIN ZMAX");
  for (int k = 0; k < robot.n; ++k)
    if (grid.split.dependent_at(k) >= 3) grid.held_angles.push_back(grid.split.dependent_at(k));
  if (!o.angles.empty() && o.angles.size() != grid.held_angles.size())
    return invalid(fmt::format("--angles: this robot holds {} controlled angle(s), got {}", grid.held_angles.size(),
                               o.angles.size()));
  for (const auto* range : {&grid.xr, &grid.yr, &grid.zs})
    for (double v : *range)
      if (!std::isfinite(v)) return not_finite("--x, --y or --z: a value is not finite");
  // The held angles: as given (0 by default), or every combination on a grid of ±range.
  std::vector<double> values{0.0};
  if (o.search_angles) {
    values.clear();
    for (double a = -o.angle_range; a <= o.angle_range + 1e-9; a += o.angle_step) values.push_back(a);
  }
  grid.angle_sets = {o.angles.empty() ? std::vector<double>(grid.held_angles.size(), 0.0) : o.angles};
  if (o.search_angles) {
    grid.angle_sets = {{}};
    for (size_t a = 0; a < grid.held_angles.size(); ++a) {
      std::vector<std::vector<double>> next;
      for (const auto& set : grid.angle_sets)
        for (double v : values) {
          next.push_back(set);
          next.back().push_back(v);
        }
      grid.angle_sets = next;
    }
  }
  return host::Error::ok();
}

// The best point over the held angles tried: feasible with the largest lowest tension, else the
// first result (a singular one diagnosed).
Point best_point(const Robot& robot, const Grid& grid, Vec6<double> pose, Vec6<double>& guess, double margin) {
  Point best;
  bool have = false;
  for (const auto& set : grid.angle_sets) {
    for (size_t a = 0; a < grid.held_angles.size(); ++a) pose[grid.held_angles[a]] = set[a];
    Point p = evaluate(robot, grid.split, pose, guess, margin);
    if (p.status != Status::kOk) p = evaluate(robot, grid.split, pose, Vec6<double>::Zero(), margin);
    for (size_t a = 0; a < grid.held_angles.size(); ++a) p.pose[grid.held_angles[a]] = pose[grid.held_angles[a]];
    if (!have || (p.feasible && (!best.feasible || p.min_tension > best.min_tension))) best = p;
    have = true;
  }
  if (best.status == Status::kOk) guess = best.pose;
  return best;
}

std::vector<Slice> map_slices(const Robot& robot, const Grid& grid, double margin) {
  std::vector<Slice> slices;
  const std::vector<double> heights = grid.plane ? std::vector<double>{std::nan("")} : grid.zs;
  for (double z : heights) {
    Slice s{z, {}};
    Vec6<double> guess = Vec6<double>::Zero();
    for (int j = 0; j < grid.g; ++j)
      // Warm start along each row from the last equilibrium found (the free coordinates move smoothly).
      for (int i = 0; i < grid.g; ++i) {
        Vec6<double> pose = Vec6<double>::Zero();
        pose[0] = grid.at(grid.xr, i);
        if (grid.plane)
          pose[2] = grid.at(grid.zs, j);
        else {
          pose[1] = grid.at(grid.yr, j);
          pose[2] = z;
        }
        s.points.push_back(best_point(robot, grid, pose, guess, margin));
      }
    slices.push_back(std::move(s));
  }
  return slices;
}

int run(const WorkspaceOptions& o) {
  Robot robot;
  if (const host::Error e = load_robot(o.robot, robot)) return fail(o.out, e);
  Grid grid;
  if (const host::Error e = make_grid(o, robot, grid)) return fail(o.out, e);
  const std::vector<Slice> slices = map_slices(robot, grid, o.margin);
  if (!o.plot.empty())
    if (const host::Error e = write_map(o, robot, grid, slices)) return fail(o.out, e);
  const std::string singular = singular_diagnosis(robot, slices);
  if (o.out.json)
    print_json(o, robot, grid, slices, singular);
  else
    print_text(o, robot, grid, slices, singular);
  return 0;
}

}  // namespace

void add_workspace_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<WorkspaceOptions>();
  CLI::App* cmd =
      app.add_subcommand("workspace", "where the equilibrium exists, every cable above a margin, and is stable");
  cmd->add_option("--robot", o->robot, "robot file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--x", o->x, "x range (m; default: the pulleys' span)")->expected(2)->type_name("XMIN XMAX");
  cmd->add_option("--y", o->y, "y range (m; default: the pulleys' span)")->expected(2)->type_name("YMIN YMAX");
  cmd->add_option("--z", o->z,
                  "heights, one map each (m; 2 cables: the range ZMIN ZMAX of the x-z map; default: "
                  "three below the pulleys)")
      ->expected(1, 16)
      ->type_name("Z1 .. Zk");
  cmd->add_option("--angles", o->angles, "the controlled angles held (e3 for 4 cables, e2 e3 for 5; rad)")
      ->expected(1, 2)
      ->type_name("A1 [A2]");
  cmd->add_option("--controlled", o->controlled,
                  "controlled coordinates (default: x z | x y z | x y z e3 | x y z e2 e3)")
      ->expected(2, 5)
      ->type_name("C1 .. Cn");
  auto* search =
      cmd->add_flag("--search-angles", o->search_angles,
                    "search the held controlled angles at each point (a grid of +-range): where equilibria exist");
  cmd->add_option("--angle-range", o->angle_range, "largest held angle searched (rad)")
      ->check(CLI::Range(0.0, 1.5))
      ->needs(search)
      ->capture_default_str();
  cmd->add_option("--angle-step", o->angle_step, "step of the held angles searched (rad)")
      ->check(CLI::Range(0.01, 1.5))
      ->needs(search)
      ->capture_default_str();
  cmd->add_option("--grid", o->grid, "points per axis")->check(CLI::Range(1, 201))->capture_default_str();
  cmd->add_option("--tension-margin", o->margin, "lowest tension a feasible pose keeps (N)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--plot", o->plot, "PNG: one map per height, coloured by the lowest tension");
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace cdpr::cli
