// cdpr path: natural frequencies along the straight path of the controlled coordinates between two
// poses (the paper's Fig. 6), as JSON, text, CSV and a PNG plot.
#include <cstdio>
#include <sstream>
#include <memory>

#include <fmt/format.h>

#include "cdpr/host/io/atomic_file.hpp"
#include "cdpr/motion/path_frequencies.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "gnuplot_plot.hpp"

namespace cdpr::cli {
namespace {

struct PathOptions {
  std::vector<std::string> cables;  // --cables: the attached subset
  std::string robot;
  std::vector<double> from, to;
  std::vector<std::string> controlled;
  int samples = 101;
  std::string angle_law = "mean";
  std::string csv, plot;
  Output out;
};

int run(const PathOptions& o) {
  Robot robot;
  if (const host::Error e = load_robot(o.robot, robot)) return fail(o.out, e);
  if (const host::Error e = apply_cables(robot, o.cables)) return fail(o.out, e);
  Vec6<double> from, to;
  if (const host::Error e = to_pose(o.from, "--from", from)) return fail(o.out, e);
  if (const host::Error e = to_pose(o.to, "--to", to)) return fail(o.out, e);
  CoordinateSplit controlled;
  if (const host::Error e = controlled_split(robot, o.controlled, controlled)) return fail(o.out, e);
  const AngleLaw law = o.angle_law == "linear" ? AngleLaw::kLinear : AngleLaw::kHoldMean;

  std::vector<PathSample> samples(o.samples);
  PathFrequencies result;
  const Status st = analyse_path(robot, controlled, from, to, law, o.samples, samples.data(), result);
  if (st != Status::kOk) {
    const double s = static_cast<double>(result.failed_sample) / (o.samples - 1);
    return fail(o.out, st, fmt::format("path sample {} (s = {:.3f})", result.failed_sample, s));
  }
  const int lambda = 6 - robot.n;

  if (!o.csv.empty()) {
    std::ostringstream csv;
    csv << "s,x,y,z,e1,e2,e3";
    for (int i = 0; i < robot.n; ++i) csv << ",tension_" << robot.cables[i].name;
    for (int j = 0; j < lambda; ++j) csv << ",f" << j + 1 << "_hz";
    csv << "\n";
    for (const PathSample& p : samples) {
      csv << fmt::format("{:.6f}", p.s);
      for (int k = 0; k < 6; ++k) csv << fmt::format(",{:.9g}", p.pose[k]);
      for (int i = 0; i < robot.n; ++i) csv << fmt::format(",{:.9g}", p.tensions[i]);
      for (int j = 0; j < lambda; ++j) csv << fmt::format(",{:.9g}", p.frequencies_hz[j]);
      csv << "\n";
    }
    if (const host::Error e = host::write_file_atomic(o.csv, csv.str())) return fail(o.out, e);
  }
  if (!o.plot.empty()) {
    PlotSpec spec;
    spec.title =
        fmt::format("{}: natural frequencies along the path (controlled angles {}): f in [{:.3f}, {:.3f}] Hz",
                    robot.name, o.angle_law == "linear" ? "linear" : "held at their mean", result.f_min, result.f_max);
    spec.x_label = "path parameter s";
    spec.y_label = "frequency [Hz]";
    for (int j = 0; j < lambda; ++j) {
      PlotSeries series{fmt::format("f_{}", j + 1), {}, {}};
      for (const PathSample& p : samples) {
        series.x.push_back(p.s);
        series.y.push_back(p.frequencies_hz[j]);
      }
      spec.series.push_back(series);
    }
    for (double f : {result.f_min, result.f_max})
      spec.series.push_back(PlotSeries{fmt::format("{:.3f} Hz", f), {0.0, 1.0}, {f, f}, true});
    if (const host::Error e = write_png_plot(o.plot, spec)) return fail(o.out, e);
  }

  if (o.out.json) {
    nlohmann::json j;
    j["status"] = "ok";
    j["robot"] = robot.name;
    nlohmann::json c = nlohmann::json::array();
    for (int k = 0; k < robot.n; ++k) c.push_back(coordinate_name(controlled.dependent_at(k)));
    j["controlled"] = c;
    j["angle_law"] = o.angle_law;
    j["f_min"] = result.f_min;
    j["f_max"] = result.f_max;
    j["stable"] = true;
    nlohmann::json list = nlohmann::json::array();
    for (const PathSample& p : samples)
      list.push_back({{"s", p.s},
                      {"pose", to_json(p.pose)},
                      {"tensions", to_json_vector(p.tensions)},
                      {"frequencies_hz", to_json_vector(p.frequencies_hz)}});
    j["samples"] = list;
    if (!o.plot.empty()) j["plot"] = o.plot;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("robot %s, %d samples from s = 0 to 1, controlled:", robot.name, o.samples);
    for (int k = 0; k < robot.n; ++k) std::printf(" %s", coordinate_name(controlled.dependent_at(k)));
    std::printf(" (controlled angles %s)\n", o.angle_law == "linear" ? "linear" : "held at their mean");
    std::printf("%8s", "s");
    for (int j = 0; j < lambda; ++j) std::printf("   f%d [Hz]", j + 1);
    std::printf("   min tension [N]\n");
    const int step = std::max(1, (o.samples - 1) / 10);
    for (int k = 0; k < o.samples; k += step) {
      const PathSample& p = samples[k];
      std::printf("%8.3f", p.s);
      for (int j = 0; j < lambda; ++j) std::printf("  %8.4f", p.frequencies_hz[j]);
      std::printf("  %10.2f\n", p.tensions.minCoeff());
    }
    std::printf("frequency range along the path: [%.4f, %.4f] Hz; every sample stable with all cables taut\n",
                result.f_min, result.f_max);
    if (!o.plot.empty()) std::printf("plot written to %s\n", o.plot.c_str());
  }
  return 0;
}

}  // namespace

void add_path_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PathOptions>();
  CLI::App* cmd = app.add_subcommand("path", "natural frequencies along the straight path between two poses");
  add_cables_option(cmd, o->cables);
  cmd->add_option("--robot", o->robot, "robot file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--from", o->from, "start pose x y z e1 e2 e3 (its controlled coordinates)")->expected(6)->required();
  cmd->add_option("--to", o->to, "goal pose x y z e1 e2 e3")->expected(6)->required();
  cmd->add_option("--controlled", o->controlled, "controlled coordinates (default per n, e.g. x y z e3 for 4 cables)")
      ->expected(1, 5)
      ->type_name("C1 .. Cn");
  cmd->add_option("--samples", o->samples, "samples along the path")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--angle-law", o->angle_law, "controlled angles: 'mean' (held, as the paper's Fig. 6) or 'linear'")
      ->capture_default_str()
      ->check(CLI::IsMember({"mean", "linear"}));
  cmd->add_option("--csv", o->csv, "write the samples as CSV");
  cmd->add_option("--plot", o->plot, "write a PNG plot of the frequencies along the path");
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace cdpr::cli
