#include "cdpr/host/calibration/calibration_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "cdpr/host/io/atomic_file.hpp"
#include "cdpr/host/io/gnuplot_plot.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"

namespace cdpr::host {
namespace {

std::string stem_of(const std::string& out) {
  return out.size() > 5 && out.compare(out.size() - 5, 5, ".yaml") == 0 ? out.substr(0, out.size() - 5) : out;
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

std::string csv_of(const std::vector<std::string>& names, const std::vector<double>& t, const Eigen::MatrixXd& y,
                   const char* fmt_value) {
  std::string text = "t";
  for (const std::string& n : names) text += "," + n;
  text += "\n";
  for (std::size_t k = 0; k < t.size(); ++k) {
    text += fmt::format("{:.6f}", t[k]);
    for (int c = 0; c < y.cols(); ++c) text += fmt::format(fmt::runtime(fmt_value), y(k, c));
    text += "\n";
  }
  return text;
}

// Per mode a panel: the frequencies measured at each pose beside the model's before and after; a last
// panel the relative errors (%) before and after.
Error write_report_png(const std::string& png, const CalibrationResult& res) {
  std::size_t modes = 0;
  for (const PoseResult& p : res.poses) modes = std::max(modes, p.f_before.size());
  std::vector<PlotSpec> panels;
  PlotSpec err{"model against measured: relative error", "pose", "%", {}, false, {}};
  PlotSeries eb("before", {}, {}), ea("after (identified)", {}, {});
  eb.points = ea.points = true;
  const std::string kMeasured = "rgb 'black'", kBefore = "rgb '#d95f02'", kAfter = "rgb '#1b9e77'";
  eb.color = kBefore;
  ea.color = kAfter;
  for (std::size_t m = 0; m < modes; ++m) {
    PlotSpec spec{fmt::format("mode {}", m + 1), "pose", "Hz", {}, false, {}};
    PlotSeries meas("measured (pencil on the torque)", {}, {}), before("model before", {}, {}),
        after("model after", {}, {});
    meas.points = before.points = after.points = true;
    meas.color = kMeasured;
    before.color = kBefore;
    after.color = kAfter;
    for (const PoseResult& p : res.poses) {
      if (m >= p.f_measured.size() || !(p.f_measured[m] > 0.0)) continue;
      const double x = p.pose + 1;
      meas.x.push_back(x);
      meas.y.push_back(p.f_measured[m]);
      before.x.push_back(x);
      before.y.push_back(p.f_before[m]);
      eb.x.push_back(x);
      eb.y.push_back(100.0 * std::fabs(p.f_before[m] - p.f_measured[m]) / p.f_measured[m]);
      if (m < p.f_after.size() && std::isfinite(p.f_after[m])) {
        after.x.push_back(x);
        after.y.push_back(p.f_after[m]);
        ea.x.push_back(x);
        ea.y.push_back(100.0 * std::fabs(p.f_after[m] - p.f_measured[m]) / p.f_measured[m]);
      }
    }
    spec.series = {meas, before, after};
    panels.push_back(spec);
  }
  err.series = {eb, ea};
  panels.push_back(err);
  return write_png_panels(png, "calibration: natural frequencies per pose", panels);
}

}  // namespace

Error CalibrationRun::configure(const CalibrationOptions& o, const std::string& robot_file) {
  options_ = o;
  robot_file_ = robot_file;
  if (o.out.empty()) return make_error(Status::kInvalidArgument, "--calibrate needs --out (the identified robot file)");
  if (Error e = refuse_output_onto_input({"--out", o.out}, {{"--robot", robot_file}}, false)) return e;
  auto tiers = parse_tiers(o.params);
  if (!tiers) return make_error(Status::kInvalidArgument, "--calibration-params: " + tiers.error().message);
  settings_ = CalibrationSettings{};
  settings_.poses = o.poses;
  settings_.grid = o.grid;
  settings_.x = o.x;
  settings_.y = o.y;
  settings_.z = o.z;
  settings_.step = o.step;
  settings_.step_time = o.step_time;
  settings_.settle = o.settle;
  settings_.record = o.record;
  settings_.min_tension = o.min_tension;
  settings_.ident.tiers = *tiers;
  settings_.ident.sigma_f = 0.005;  // Hz: the rigid model against elastic cables, not the pencil's σ
  for (const auto& [name, range] :
       {std::pair{"--calibration-x", &o.x}, std::pair{"--calibration-y", &o.y}, std::pair{"--calibration-z", &o.z}})
    if (!range->empty() && !((*range)[0] < (*range)[1]))
      return make_error(Status::kInvalidArgument, std::string(name) + ": MIN MAX with MIN < MAX (m)");
  if (const Error e = check_calibration_settings(settings_)) return make_error(e.status, "--calibrate: " + e.message);
  return Error::ok();
}

Error CalibrationRun::goals(const RunSetup& s, const RunRequest& request, std::vector<GoalSpec>& goals) {
  if (!s.from_given) return make_error(Status::kInvalidArgument, "--calibrate needs --from (where the platform is)");
  settings_.ea = s.defaults.elasticity.ea;  // 0 with --rigid-cables
  settings_.plant = s.plant;
  const ExcitationCheck check = [&](const Vec6<double>& from, const Vec6<double>& to, double T) {
    GoalSpec g;
    g.goal = to;
    g.unshaped = true;
    g.T = T;
    PreparedMove m;
    return plan_goal_spec(s, request, "the excitation", 0, from, g, m);
  };
  auto plan = plan_calibration(s.robot(), s.controlled, settings_, check);
  if (!plan) return plan.error();
  plan_ = std::move(*plan);
  std::fprintf(stderr,
               "calibration: %d poses of %d candidates (%d feasible, %d excitations refused); log det of the "
               "information %.1f (priors alone %.1f, %d random sets of as many poses: mean %.1f, best %.1f); "
               "excitation %.3f m in %.3f s or more (each pose's shortest period), record %.1f s\n",
               static_cast<int>(plan_.poses.size()), plan_.candidates, plan_.feasible, plan_.refused, plan_.log_det,
               plan_.log_det_prior, settings_.random_sets, plan_.log_det_random_mean, plan_.log_det_random_max,
               settings_.step, plan_.step_time, settings_.record);
  if (plan_.refused > 0) std::fprintf(stderr, "calibration: excitations refused: %s\n", plan_.refusals.text().c_str());
  // The visiting order: each next pose the nearest (in position) to the last, from the start; each
  // approach (shaped, the program's law and T) planned from where the last excitation leaves the
  // winches, and a pose whose approach the check refuses is left out (said).
  std::vector<CalibrationPose> order, pool = plan_.poses;
  std::size_t spare = 0;
  RefusalTally left_out;
  Vec6<double> at = s.start_pose;
  while (!pool.empty()) {
    std::size_t next = 0;
    for (std::size_t c = 1; c < pool.size(); ++c)
      if ((pool[c].approach.head<3>() - at.head<3>()).norm() < (pool[next].approach.head<3>() - at.head<3>()).norm())
        next = c;
    const CalibrationPose p = pool[next];
    pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(next));
    GoalSpec a;
    a.goal = p.approach;
    a.hold = settings_.settle;
    // The robot is not calibrated yet: the approach's shaper is robust over the band (the band
    // shaper). With the program's multi-mode ZV shaper, the 3-cable prototype's approaches left the
    // true robot swinging by 0.03-0.09 rad, and at that amplitude it rings up to 20 % off the linear
    // model's frequencies; two approaches slackened a cable.
    a.robust = true;
    GoalSpec e;
    e.goal = p.pose;
    e.unshaped = true;
    e.T = p.step_time;
    e.hold = settings_.record;
    PreparedMove ma, me;
    Error refused = plan_goal_spec(s, request, "the approach", 0, at, a, ma);
    if (refused) {  // the band shaper finds none for every band (20:1 on the 2-cable prototype): the program's
      a.robust = false;
      if (!plan_goal_spec(s, request, "the approach", 0, at, a, ma)) refused = Error::ok();
    }
    Vec6<double> after = p.approach;
    EquilibriumAnalysis eq;
    if (!refused && analyse_at_lengths(s.robot(), ma.move.report().tensions.held_lengths, ma.record.plan.goal, {},
                                       eq) == Status::kOk)
      after = eq.pose;
    if (!refused) refused = plan_goal_spec(s, request, "the excitation", 0, after, e, me);
    if (refused) {
      left_out.add(refused);
      const bool replaced = spare < plan_.spares.size();
      std::fprintf(stderr, "calibration: a pose left out (%.3f %.3f %.3f)%s: %s\n", p.pose[0], p.pose[1], p.pose[2],
                   replaced ? ", the next spare instead" : "", refused.message.c_str());
      if (replaced) pool.push_back(plan_.spares[spare++]);
      continue;
    }
    if (analyse_at_lengths(s.robot(), me.move.report().tensions.held_lengths, me.record.plan.goal, {}, eq) ==
        Status::kOk)
      at = eq.pose;
    else
      at = p.pose;
    a.tag = e.tag = static_cast<int>(order.size());
    goals.push_back(a);
    goals.push_back(e);
    order.push_back(p);
  }
  // Fewer than asked: refused before anything moves, with why (every feasible candidate was tried).
  if (static_cast<int>(order.size()) < settings_.poses)
    return make_error(Status::kRefused,
                      fmt::format("calibration: {} of the {} poses asked for can be visited: of {} candidates in the "
                                  "region {} are feasible, {} excitations were refused ({}), and {} poses were left "
                                  "out on the way ({}); ask fewer --poses, a smaller --excitation-step, or another "
                                  "--calibration-x/-y/-z",
                                  order.size(), settings_.poses, plan_.candidates, plan_.feasible, plan_.refused,
                                  plan_.refused ? plan_.refusals.text() : "none", left_out.total(),
                                  left_out.total() ? left_out.text() : "none"));
  plan_.poses = std::move(order);
  return Error::ok();
}

CalibrationRecorder& CalibrationRun::start(const RunSetup& s, const control::WinchController& controller,
                                           LineSink* lines) {
  recorder_ = std::make_unique<CalibrationRecorder>(s, controller, static_cast<int>(plan_.poses.size()), lines);
  return *recorder_;
}

// The report: printed (stderr) and as OUT.report.json holds it.
nlohmann::json CalibrationRun::report_json(const CalibrationResult& res, std::size_t recorded) const {
  const int n = static_cast<int>(res.poses.empty() ? 0 : res.poses.front().lengths.size());
  nlohmann::json poses = nlohmann::json::array();
  std::fprintf(stderr, "calibration: per pose, frequencies (Hz) measured | model before | model after\n");
  for (const PoseResult& p : res.poses) {
    const CalibrationPose& cp = plan_.poses[p.pose];
    nlohmann::json j;
    j["pose"] = p.pose + 1;
    j["target"] = std::vector<double>(cp.pose.data(), cp.pose.data() + 6);
    j["excitation_time_s"] = cp.step_time;
    j["lengths"] = std::vector<double>(p.lengths.data(), p.lengths.data() + p.lengths.size());
    j["torque_permille_mean"] = std::vector<double>(p.torque_permille.data(), p.torque_permille.data() + n);
    j["min_torque_permille"] = p.min_torque_permille;
    j["f_measured"] = p.f_measured;  // as the rigid model sees it (f_raw × elastic_ratio)
    j["f_raw"] = p.f_raw;
    j["elastic_ratio"] = p.elastic_ratio;
    j["f_sigma"] = p.f_sigma;
    j["mac"] = p.mac;          // the pair's shape agreement in the tensions (null: not found)
    j["missing"] = p.missing;  // the model modes not found, each with why
    j["f_before"] = p.f_before;
    j["f_after"] = p.f_after;
    j["problem"] = p.problem;
    j["pencil_modes"] = static_cast<int>(p.estimate.modes.size());
    nlohmann::json pencil = nlohmann::json::array();  // every mode the pencil found, paired or not
    for (const EstimatedMode& m : p.estimate.modes)
      pencil.push_back({{"f", m.frequency_hz},
                        {"sigma", m.uncertainty_hz},
                        {"damping", finite_or_null(m.damping)},
                        {"amplitude_permille", m.amplitude}});
    j["pencil"] = pencil;
    j["pencil_mode"] = p.pencil_mode;  // per model mode its index in "pencil" (-1: none)
    j["f_model_paired"] = p.f_model;   // the model's frequencies the pairing used (the robot identified's)
    poses.push_back(j);
    std::string line = fmt::format("  pose {:2d}:", p.pose + 1);
    const auto hz = [](const std::vector<double>& v, std::size_t m) {
      return m < v.size() && std::isfinite(v[m]) ? fmt::format("{:.4f}", v[m]) : std::string("-");
    };
    for (std::size_t m = 0; m < p.f_before.size(); ++m)
      line += fmt::format("  {} | {} | {}", hz(p.f_measured, m) != "-" ? hz(p.f_measured, m) : "not found",
                          hz(p.f_before, m), hz(p.f_after, m));
    if (!p.problem.empty())
      line += "  (" + p.problem + ")";
    else if (!p.missing.empty())
      line += "  (" + p.missing + ": left out of the fit)";
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  nlohmann::json params = nlohmann::json::array();
  std::fprintf(
      stderr,
      "calibration: %s after %d iterations, reduced chi2 %.3g; parameters (initial -> identified +- 1 sigma):\n",
      res.ident.termination.c_str(), res.ident.iterations, res.ident.chi2_reduced);
  for (const ParameterEstimate& e : res.ident.parameters) {
    params.push_back(
        {{"name", e.name}, {"initial", e.initial}, {"value", e.value}, {"sigma", finite_or_null(e.sigma)}});
    std::fprintf(stderr, "  %-14s %12.6g -> %12.6g +- %.3g\n", e.name.c_str(), e.initial, e.value, e.sigma);
  }
  nlohmann::json report = nlohmann::json::object();
  report["robot_file"] = robot_file_;
  report["out"] = options_.out;
  report["poses_requested"] = settings_.poses;
  report["poses_recorded"] = static_cast<int>(recorded);
  report["rows"] = static_cast<int>(res.rows.size());
  report["design"] = {{"candidates", plan_.candidates},
                      {"feasible", plan_.feasible},
                      {"refused", plan_.refused},
                      {"log_det", plan_.log_det},
                      {"log_det_prior", plan_.log_det_prior},
                      {"log_det_random_mean", plan_.log_det_random_mean},
                      {"log_det_random_max", plan_.log_det_random_max},
                      {"random_sets", settings_.random_sets}};
  report["excitation"] = {{"step_m", settings_.step},
                          {"time_s", plan_.step_time},
                          {"law", "std"},
                          {"settle_s", settings_.settle},
                          {"record_s", settings_.record}};
  report["poses"] = poses;
  report["parameters"] = params;
  report["length_offsets"] = res.ident.offsets;
  report["rated_torques"] = settings_.rated_torques;  // N·m, 0x6076 per drive (0: unknown: no tensions)
  report["tensions_used"] = !res.rows.empty() && res.rows.front().has_tensions;
  report["termination"] = res.ident.termination;
  report["chi2_reduced"] = res.ident.chi2_reduced;
  report["converged"] = res.ident.converged;
  return report;
}

Error CalibrationRun::finish(const RunSetup& s, nlohmann::json& report) {
  const Robot& robot = s.robot();
  const std::vector<PoseRecord> records = recorder_->records();
  const std::string stem = stem_of(options_.out);
  std::vector<std::string> length_names;
  for (int i = 0; i < robot.n; ++i) length_names.push_back(std::string("length_") + robot.cables[i].name);
  for (const PoseRecord& r : records) {
    const OscillationRecord rec = torque_record(robot, r);
    const std::string base = fmt::format("{}.pose{:02d}", stem, r.pose + 1);
    if (Error e = write_file_atomic(base + ".csv", csv_of(rec.names, r.t, r.torque, ",{:.0f}"))) return e;
    if (Error e = write_file_atomic(base + ".lengths.csv", csv_of(length_names, r.t, r.lengths, ",{:.7f}"))) return e;
  }
  std::fprintf(stderr, "calibration: %d of the %d poses asked for recorded; estimating and identifying\n",
               static_cast<int>(records.size()), settings_.poses);
  settings_.rated_torques = recorder_->rated_torques();
  CalibrationResult res;
  if (Error e = analyse_calibration(robot, plan_, records, settings_, res)) return e;
  // The rows (measured: --robot's encoder zeros) and the same through OUT's.
  std::vector<std::vector<double>> f_model;
  for (const PoseResult& p : res.poses)
    if (p.problem.empty()) f_model.push_back(p.f_before);
  if (Error e = write_file_atomic(
          stem + ".rows.json",
          rows_json(
              robot, res.rows, f_model,
              "measured by the drives through the encoder zeros of " + robot_file_ +
                  (settings_.ea > 0.0 ? fmt::format(", each + its elastic stretch T l/EA (EA {:g} N)", settings_.ea)
                                      : std::string()))))
    return e;
  // The report whatever comes next: why a pose gave no row, and the fit as far as it got.
  report = report_json(res, records.size());
  if (Error e = write_file_atomic(stem + ".report.json", report.dump(2) + "\n")) return e;
  // As `cdpr ident`: a fit that did not converge writes no robot (the rows and records are written:
  // `cdpr ident` can take them up with other settings).
  if (res.ident_error)
    return make_error(res.ident_error.status, "calibration: identification: " + res.ident_error.message +
                                                  " (no robot file written; " + stem + ".rows.json holds the rows, " +
                                                  stem + ".report.json the poses)");
  // A fit that does not explain its records (a mode mispaired, a model that lacks what the robot
  // does): its parameters would be what the misfit pulls them to. Said, and no robot is written.
  if (res.ident.chi2_reduced > options_.max_chi2) {
    return make_error(Status::kRefused,
                      fmt::format("calibration: the fit does not explain the records: reduced chi2 {:.3g}, above "
                                  "--max-chi2 {:g} (the per-pose table above shows where the model and the "
                                  "measurements part); no robot file written ({}.rows.json holds the rows, "
                                  "{}.report.json the fit)",
                                  res.ident.chi2_reduced, options_.max_chi2, stem, stem));
  }
  std::vector<ExperimentRow> moved = res.rows;
  for (ExperimentRow& row : moved)
    for (int c = 0; c < row.n_cables; ++c) row.lengths[c] += res.ident.offsets[row.cables[c]];
  if (Error e = write_file_atomic(stem + ".experiments.json",
                                  rows_json(robot, moved, f_model,
                                            "re-expressed for " + options_.out +
                                                ": each length + the offset identified for its cable (its new "
                                                "encoder zero)")))
    return e;
  // The identified robot: --robot's text with the identified numbers, else written whole.
  std::string text;
  if (auto original = read_file_capped(robot_file_, 1 << 20, "robot files")) {
    if (auto edited = update_robot_yaml(*original, s.file, res.ident.robot)) text = *edited;
  }
  if (text.empty())
    text = fmt::format("# identified by --calibrate from {} ({} poses)\n", robot_file_, res.rows.size()) +
           robot_to_yaml(res.ident.robot, s.file.has_sim ? &s.file.sim : nullptr);
  if (Error e = write_file_atomic(options_.out, text)) return e;

  // The PNG beside it: a missing gnuplot is said, not a failed calibration (the JSON has it all).
  if (const Error png = write_report_png(stem + ".report.png", res))
    std::fprintf(stderr, "warning: calibration: no %s.report.png: %s\n", stem.c_str(), png.message.c_str());
  else
    report["png"] = stem + ".report.png";
  if (Error e = write_file_atomic(stem + ".report.json", report.dump(2) + "\n")) return e;
  std::fprintf(stderr, "calibration: wrote %s (and %s.rows.json, .experiments.json, .report.json/.png, .poseNN.csv)\n",
               options_.out.c_str(), stem.c_str());
  return Error::ok();
}

}  // namespace cdpr::host
