// `cdpr estimate`: natural frequencies, damping, amplitudes and mode shapes from an oscillation record
// (a motion-capture export: header row, time in s, then channels), by the matrix pencil refined with
// Ceres (default) or the paper's FFT pipeline (eq. 56-59).
// `cdpr experiment`: a free-oscillation experiment on the simulated robot at cable lengths or at a
// pose, written as such a record.
// `cdpr campaign`: the paper's Section V on the simulated robot, per architecture: equilibria over
// the workspace, an experiment at each, both estimators, modes paired with the model's by MAC; the
// analogue of Tables 3-4 and of Fig. 5 (--plot).
#include <cmath>
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cdpr/statics/hanging_guess.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/estimation/fft_estimator.hpp"
#include "cdpr/host/estimation/free_decays.hpp"
#include "cdpr/host/estimation/free_oscillation.hpp"
#include "cdpr/host/estimation/marker_repair.hpp"
#include "cdpr/host/estimation/mocap_export.hpp"
#include "cdpr/host/estimation/pushed_oscillation.hpp"
#include "cdpr/host/estimation/oscillation_campaign.hpp"
#include "cdpr/host/estimation/pencil_estimator.hpp"
#include "cdpr/host/estimation/record_import.hpp"
#include "cdpr/host/io/atomic_file.hpp"
#include "gnuplot_plot.hpp"

namespace cdpr::cli {
namespace {

// ---------------------------------------------------------------------------------------------- estimate
struct EstimateOptions {
  std::string csv, method = "pencil", robot;
  int max_modes = 6;
  double max_gap = 0.1;  // s: the longest marker gap filled
  bool decays = false;   // cut the record into its free decays (hand pushes)
  double window = 1.0;   // s: about the longest period (the decay finder's averaging)
  Output out;
};

nlohmann::json repair_json(const host::MarkerRepairReport& r) {
  nlohmann::json markers = nlohmann::json::array();
  for (const host::MarkerRepairReport::Marker& m : r.markers)
    markers.push_back({{"name", m.name},
                       {"unseen_frames", m.unseen},
                       {"longest_gap_frames", m.longest_gap},
                       {"gaps_filled", m.gaps_filled},
                       {"frames_filled", m.frames_filled},
                       {"swaps", m.swaps},
                       {"dropped", m.dropped},
                       {"why", m.why}});
  return {{"markers", markers},
          {"swaps", r.swaps},
          {"max_gap_frames", r.max_gap_frames},
          {"first_frame", r.first_frame + 1},
          {"last_frame", r.last_frame + 1}};
}

nlohmann::json decays_json(const host::DecayAnalysis& a) {
  nlohmann::json decays = nlohmann::json::array(), modes = nlohmann::json::array();
  for (const host::FreeDecay& d : a.decays) {
    nlohmann::json f = nlohmann::json::array();
    for (const host::EstimatedMode& m : d.estimate.modes) f.push_back(m.frequency_hz);
    decays.push_back({{"start", d.start},
                      {"end", d.end},
                      {"release", number_or_null(d.release >= 0 ? d.release : NAN)},
                      {"frequencies_hz", f},
                      {"termination", d.estimate.termination},
                      {"residual", d.estimate.noise_rms},
                      {"refused", d.refused},
                      {"dropped", d.dropped}});
  }
  for (const host::DecayMode& m : a.modes)
    modes.push_back({{"frequency_hz", m.frequency_hz},
                     {"sigma_hz", m.sigma_hz},
                     {"backbone", m.backbone},
                     {"slope", m.slope},
                     {"slope_sigma", m.slope_sigma},
                     {"birge", m.birge},
                     {"decays", m.decay},
                     {"decay_frequencies_hz", m.f},
                     {"decay_sigma_hz", m.sigma},
                     {"decay_amplitudes", m.amplitude},
                     {"decay_damping", m.damping},
                     {"shape", m.shape},
                     {"note", m.note}});
  nlohmann::json pushes = nlohmann::json::array();
  for (const host::DecayAnalysis::Push& p : a.pushes) pushes.push_back({{"start", p.start}, {"release", p.release}});
  return {{"contacts", a.contacts}, {"pushes", pushes}, {"decays", decays}, {"modes", modes}, {"notes", a.notes}};
}

// --decays: the record cut into its free decays, the modes at small amplitude.
int run_decays(const EstimateOptions& o, const host::ImportedRecord& read) {
  host::DecayOptions d;
  d.window = o.window;
  d.pencil.max_modes = o.max_modes;
  if (!o.robot.empty()) {
    const host::Result<host::RobotFile> r = host::load_robot_file(o.robot);
    if (!r) return fail(o.out, {Status::kInvalidRobot, r.error().message});
    d.modes = 6 - r->robot.n;  // the free coordinates
  }
  const host::Result<host::DecayAnalysis> a = host::analyse_free_decays(read.record, d);
  if (!a) return fail(o.out, {a.error().status, o.csv + ": " + a.error().message});
  if (o.out.json) {
    nlohmann::json j = decays_json(*a);
    j["status"] = "ok";
    j["error"] = "";
    j["format"] = read.format;
    if (read.format != "record") j["repair"] = repair_json(read.repair);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %d push(es) found, %zu free decay(s)\n", o.csv.c_str(), a->contacts, a->decays.size());
  for (const host::FreeDecay& f : a->decays) {
    std::printf("  %7.2f-%7.2f s%s:", f.start, f.end,
                f.release >= 0 ? fmt::format(" (released at {:.2f} s)", f.release).c_str() : "");
    if (!f.refused.empty()) std::printf(" not used: %s", f.refused.c_str());
    for (const host::EstimatedMode& m : f.estimate.modes) std::printf(" %.4f", m.frequency_hz);
    std::printf("%s\n", f.refused.empty() ? " Hz" : "");
    for (const std::string& x : f.dropped) std::printf("    mode not used: %s\n", x.c_str());
  }
  std::printf(
      "  mode  small-amplitude f (Hz)  +-1 sigma (Hz)  from            decays  per decay f (Hz) at amplitude\n");
  for (std::size_t k = 0; k < a->modes.size(); ++k) {
    const host::DecayMode& m = a->modes[k];
    std::printf("  %4zu  %22.5f  %14.5f  %-15s %6zu ", k + 1, m.frequency_hz, m.sigma_hz,
                m.backbone ? "backbone f0" : "mean", m.f.size());
    for (std::size_t i = 0; i < m.f.size(); ++i) std::printf(" %.4f@%.3g", m.f[i], m.amplitude[i]);
    std::printf("%s\n", m.note.empty() ? "" : ("  (" + m.note + ")").c_str());
  }
  for (const std::string& n : a->notes) std::printf("note: %s\n", n.c_str());
  return 0;
}

nlohmann::json estimate_json(const host::FrequencyEstimate& e, const std::vector<std::string>& channels) {
  nlohmann::json j;
  j["status"] = e.ok() ? "ok" : status_name(e.status);
  j["error"] = e.error;
  j["method"] = e.method;
  j["channels"] = channels;
  nlohmann::json f = nlohmann::json::array(), d = nlohmann::json::array(), a = nlohmann::json::array(),
                 s = nlohmann::json::array(), u = nlohmann::json::array(), ds = nlohmann::json::array();
  for (const host::EstimatedMode& m : e.modes) {
    f.push_back(m.frequency_hz);
    d.push_back(number_or_null(m.damping));
    ds.push_back(number_or_null(m.damping_sigma));
    a.push_back(m.amplitude);
    s.push_back(m.shape);
    u.push_back(number_or_null(m.uncertainty_hz));
  }
  j["frequencies_hz"] = f;
  j["damping"] = d;
  j["damping_sigma"] = ds;
  j["amplitudes"] = a;
  j["mode_shapes"] = s;
  j["uncertainty_hz"] = u;
  if (e.method == "pencil") {
    j["noise_rms"] = e.noise_rms;
    j["iterations"] = e.iterations;
    j["termination"] = e.termination;
  }
  return j;
}

int run_estimate(const EstimateOptions& o) {
  host::MarkerRepairOptions ro;
  ro.max_gap = o.max_gap;
  host::Result<host::ImportedRecord> read = host::read_oscillation_file(o.csv, ro);
  if (!read) return fail(o.out, read.error());
  if (o.decays) return run_decays(o, *read);
  const host::OscillationRecord& record = read->record;
  host::FrequencyEstimate e;
  if (o.method == "fft") {
    host::FftOptions fo;
    fo.max_modes = o.max_modes;
    e = host::estimate_fft(record, fo);
  } else {
    host::PencilOptions po;
    po.max_modes = o.max_modes;
    e = host::estimate_pencil(record, po);
  }
  if (!e.ok()) return fail(o.out, {e.status, o.csv + ": " + e.error});
  if (o.out.json) {
    nlohmann::json j = estimate_json(e, record.names);
    j["format"] = read->format;
    if (read->format != "record") j["repair"] = repair_json(read->repair);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s (%s): %d samples at %.6g Hz over %.4g s, %d channel(s); method %s\n", o.csv.c_str(),
              read->format == "record" ? "t + channels" : (read->format + " export").c_str(), record.samples(),
              1.0 / record.sample_period(), (record.samples() - 1) * record.sample_period(), record.channels(),
              e.method.c_str());
  std::printf("%s", host::repair_summary(read->repair).c_str());
  std::printf("  mode  frequency (Hz)   +-1 sigma (Hz)   damping ratio   amplitude   largest in\n");
  for (std::size_t k = 0; k < e.modes.size(); ++k) {
    const host::EstimatedMode& m = e.modes[k];
    std::size_t big = 0;
    for (std::size_t c = 0; c < m.shape.size(); ++c)
      if (std::fabs(m.shape[c]) > std::fabs(m.shape[big])) big = c;
    std::printf("  %4zu  %14.6f   %14.2e   %13s   %9.4g   %s\n", k + 1, m.frequency_hz, m.uncertainty_hz,
                std::isfinite(m.damping) ? fmt::format("{:.5f}", m.damping).c_str() : "-", m.amplitude,
                record.names[big].c_str());
  }
  if (e.method == "pencil")
    std::printf("fit residual %.3g (rms over channels), %d Ceres iterations (%s)\n", e.noise_rms, e.iterations,
                e.termination.c_str());
  else
    std::printf("uncertainty: the amplitude-weighted spread of the channels' peaks (eq. 59)\n");
  return 0;
}

// -------------------------------------------------------------------------------------------- experiment
struct ExperimentOptions {
  std::string robot, csv, format = "csv";
  int gaps = 0, swaps = 0;  // the Nexus export's dropouts
  int pushes = 0;           // > 0: a hand-push record (run_pushed_oscillation) instead of one release
  std::vector<double> pose, lengths, guess;
  double duration = 10.0, rate = 100.0, noise_mm = 0.1, displacement_mm = 1.0, ea = 0.0;
  std::uint64_t seed = 1;
  Output out;
};

host::Error experiment_settings(const std::string& robot_path, double ea, double duration, double rate, double noise_mm,
                                double displacement_mm, std::uint64_t seed, Robot& robot,
                                host::FreeOscillationSettings& s) {
  const host::Result<host::RobotFile> r = host::load_robot_file(robot_path);
  if (!r) return {Status::kInvalidRobot, r.error().message};
  robot = r->robot;
  s.plant = r->sim;
  if (ea > 0.0) s.plant.ea = ea;
  s.duration = duration;
  s.rate = rate;
  s.noise = 1e-3 * noise_mm;
  s.displacement = 1e-3 * displacement_mm;
  s.seed = seed;
  return host::Error::ok();
}

// The record as asked: the plain CSV, or a Nexus trajectories export with the camera's dropouts.
host::Error write_experiment_record(const ExperimentOptions& o, const host::OscillationRecord& record) {
  if (o.format == "csv") return host::write_record_csv(o.csv, record);
  host::Result<host::MarkerTrack> track = host::marker_track_from_record(record);
  if (!track) return track.error();
  for (std::size_t m = 0; m < track->markers.size(); ++m) track->markers[m] = fmt::format("platform:points{}", m + 1);
  host::DropoutSettings d;
  d.gaps = o.gaps;
  d.swaps = o.swaps;
  d.seed = o.seed + 7919;
  host::add_dropouts(*track, d);
  return host::write_file_atomic(o.csv, host::format_nexus_trajectories(*track, o.format == "nexus-tab" ? '\t' : ','));
}

// --pushes N: the hand pushes the platform N times (each push about --displacement-mm), the record
// written as asked; beside it the pushes (the truth a decay finder is checked against) and the plant's
// linearised frequencies.
int run_pushed_experiment(const ExperimentOptions& o, const Robot& robot, const VecN<double>& lengths,
                          const Vec6<double>& guess, const host::FreeOscillationSettings& s) {
  host::PushSettings p;
  p.pushes = o.pushes;
  p.displacement = s.displacement;
  host::Result<host::PushedOscillationExperiment> ran = host::run_pushed_oscillation(robot, lengths, guess, s, p);
  if (!ran) return fail(o.out, ran.error());
  if (const host::Error e = write_experiment_record(o, ran->record)) return fail(o.out, e);
  nlohmann::json pushes = nlohmann::json::array();
  for (std::size_t k = 0; k < ran->contact_start.size(); ++k)
    pushes.push_back({{"start", ran->contact_start[k]}, {"release", ran->contact_end[k]}});
  if (o.out.json) {
    nlohmann::json j = analysis_json(robot, ran->model);
    j["csv"] = o.csv;
    j["samples"] = ran->record.samples();
    j["pushes"] = pushes;
    j["plant_hz"] = ran->plant_hz;
    j["min_tension"] = ran->min_tension;
    j["slack_events"] = ran->slack_events;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%d hand pushes on %s (%.2f mm each), %.4g s at %.4g Hz; plant's linearised frequencies (Hz):", o.pushes,
              robot.name, o.displacement_mm, ran->record.t.back(), s.rate);
  for (double f : ran->plant_hz) std::printf(" %.5f", f);
  std::printf("\nlowest tension %.3g N; wrote %s\n", ran->min_tension, o.csv.c_str());
  return 0;
}

int run_experiment(const ExperimentOptions& o) {
  Robot robot;
  host::FreeOscillationSettings s;
  if (const host::Error e =
          experiment_settings(o.robot, o.ea, o.duration, o.rate, o.noise_mm, o.displacement_mm, o.seed, robot, s))
    return fail(o.out, e);
  VecN<double> lengths(robot.n);
  Vec6<double> guess;
  if (!o.lengths.empty()) {
    if (static_cast<int>(o.lengths.size()) != robot.n)
      return fail(o.out, {Status::kInvalidArgument,
                          fmt::format("--lengths needs {} lengths, got {}", robot.n, o.lengths.size())});
    for (int i = 0; i < robot.n; ++i) lengths[i] = o.lengths[i];
    if (!lengths.allFinite()) return fail(o.out, {Status::kNotFinite, "a cable length is not finite"});
    if (!o.guess.empty()) {
      if (const host::Error e = to_pose(o.guess, "--guess", guess)) return fail(o.out, e);
    } else if (hanging_pose_guess(robot, lengths, guess) != Status::kOk) {
      return fail(o.out, {Status::kInvalidArgument, "no initial guess from these lengths"});
    }
  } else {
    Vec6<double> pose;
    if (const host::Error e = to_pose(o.pose, "--pose", pose)) return fail(o.out, e);
    CoordinateSplit split;
    default_controlled_split(robot.n, split);
    EquilibriumAnalysis a;
    const Status st = analyse_at_controlled(robot, split, pose, AnalysisOptions{}, a);
    if (st != Status::kOk) return fail(o.out, st, "equilibrium at --pose");
    lengths = a.lengths;
    guess = a.pose;
  }
  if (o.pushes > 0) return run_pushed_experiment(o, robot, lengths, guess, s);
  host::Result<host::FreeOscillationExperiment> ran = host::run_free_oscillation(robot, lengths, guess, s);
  if (!ran) return fail(o.out, ran.error());
  const host::FreeOscillationExperiment& x = *ran;
  if (const host::Error e = write_experiment_record(o, x.record)) return fail(o.out, e);
  const int lambda = x.model.modal.lambda;
  if (o.out.json) {
    nlohmann::json j = analysis_json(robot, x.model);
    j["csv"] = o.csv;
    j["samples"] = x.record.samples();
    j["channels"] = x.record.names;
    j["released"] = to_json(x.released);
    j["plant_rest"] = to_json(x.rest);
    j["min_tension"] = x.min_tension;
    j["slack_events"] = x.slack_events;
    j["ea"] = s.plant.ea;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("free oscillation of %s at lengths", robot.name);
  for (int i = 0; i < robot.n; ++i) std::printf(" %.4f", lengths[i]);
  std::printf(" m (EA %.3g N): released %.2f mm from rest, %d markers, %.4g s at %.4g Hz, noise %.3g mm\n", s.plant.ea,
              o.displacement_mm, x.record.channels() / 3, s.duration, s.rate, o.noise_mm);
  std::printf("model frequencies (Hz):");
  for (int j = 0; j < lambda; ++j) std::printf(" %.5f", x.model.modal.frequencies_hz[j]);
  std::printf("\nlowest tension %.3g N%s; wrote %s\n", x.min_tension,
              x.slack_events ? fmt::format(", {} slack event(s): not a free oscillation", x.slack_events).c_str() : "",
              o.csv.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------------- campaign
struct CampaignOptions {
  std::vector<std::string> robots;
  int equilibria = 30;
  std::uint64_t seed = 1;
  double duration = 10.0, rate = 100.0, noise_mm = 0.1, displacement_mm = 1.0, ea = 0.0;
  std::string plot, experiments_out;
  Output out;
};

nlohmann::json campaign_modes_json(const host::CampaignResult& r) {
  nlohmann::json modes = nlohmann::json::array();
  for (const host::ModeStatistics& m : r.modes)
    modes.push_back({{"mode", m.mode},
                     {"pencil",
                      {{"found", m.found_pencil},
                       {"mean_error_pct", m.mean_pencil},
                       {"max_error_pct", m.max_pencil},
                       {"max_case", m.max_pencil_case},
                       {"mean_sigma_pct", m.mean_sigma_pencil}}},
                     {"fft",
                      {{"found", m.found_fft},
                       {"mean_error_pct", m.mean_fft},
                       {"max_error_pct", m.max_fft},
                       {"max_case", m.max_fft_case},
                       {"mean_sigma_pct", m.mean_sigma_fft}}}});
  return modes;
}

// What the campaign's cases add up to over every robot: the figure's series and the experiment rows.
struct CampaignFigure {
  PlotSeries model{"model", {}, {}}, pencil{"pencil + Ceres", {}, {}}, fft{"paper's FFT (eq. 56-59)", {}, {}};
  nlohmann::json experiment_rows = nlohmann::json::array();
  int index = 0;  // experiments so far, from 1
};

// One case: its JSON, its points in the figure and its row for `cdpr ident`.
nlohmann::json campaign_case_json(const Robot& robot, const host::CampaignCase& c, CampaignFigure& g) {
  ++g.index;
  const int lambda = c.experiment.model.modal.lambda;
  nlohmann::json f_model = nlohmann::json::array(), f_p = nlohmann::json::array(), f_f = nlohmann::json::array();
  for (int j = 0; j < lambda; ++j) {
    const double f = c.experiment.model.modal.frequencies_hz[j];
    f_model.push_back(f);
    g.model.x.push_back(g.index);
    g.model.y.push_back(f);
    const double ep = host::relative_error_pct(c, j, true), ef = host::relative_error_pct(c, j, false);
    f_p.push_back(number_or_null(std::isfinite(ep) ? f * (1 + ep / 100) : NAN));
    f_f.push_back(number_or_null(std::isfinite(ef) ? f * (1 + ef / 100) : NAN));
    if (std::isfinite(ep)) {
      g.pencil.x.push_back(g.index + 0.15);
      g.pencil.y.push_back(f * (1 + ep / 100));
    }
    if (std::isfinite(ef)) {
      g.fft.x.push_back(g.index + 0.3);
      g.fft.y.push_back(f * (1 + ef / 100));
    }
  }
  // As `cdpr ident` reads experiments: the pencil's estimates in the model's order (0: not found).
  nlohmann::json names = nlohmann::json::array(), f_exp = nlohmann::json::array();
  for (int i = 0; i < robot.n; ++i) names.push_back(robot.cables[i].name);
  for (const auto& v : f_p) f_exp.push_back(v.is_null() ? 0.0 : v.get<double>());
  g.experiment_rows.push_back({{"exp", g.index},
                               {"robot", robot.name},
                               {"cables", names},
                               {"l", to_json_vector(c.lengths)},
                               {"f_exp", f_exp},
                               {"f_model", f_model}});
  return {{"lengths", to_json_vector(c.lengths)},
          {"pose", to_json(c.experiment.model.pose)},
          {"f_model", f_model},
          {"f_pencil", f_p},
          {"f_fft", f_f},
          {"min_gap_hz", c.min_gap_hz},
          {"close_pair", c.close_pair}};
}

void print_campaign_text(const CampaignOptions& o, const Robot& robot, const host::CampaignSettings& s,
                         const host::CampaignResult& r) {
  std::printf("%s: %d equilibria (%d tried), EA %.3g N, released %.2f mm, noise %.3g mm, %.4g s at %.4g Hz\n",
              robot.name, static_cast<int>(r.cases.size()), r.attempts, s.experiment.plant.ea, o.displacement_mm,
              o.noise_mm, o.duration, o.rate);
  std::printf(
      "  mode | pencil + Ceres: found  mean|df|%%  max|df|%% (case)  mean sigma%% | paper's FFT: found  mean|df|%% "
      " "
      "max|df|%% (case)  mean sigma%% (59)\n");
  for (const host::ModeStatistics& m : r.modes)
    std::printf(
        "  %4d |              %2d/%-2d  %8.4f  %8.4f (%2d)   %9.4f |           %2d/%-2d  %8.3f  %8.3f (%2d)   "
        "%9.3f\n",
        m.mode, m.found_pencil, s.equilibria, m.mean_pencil, m.max_pencil, m.max_pencil_case, m.mean_sigma_pencil,
        m.found_fft, s.equilibria, m.mean_fft, m.max_fft, m.max_fft_case, m.mean_sigma_fft);
  for (std::size_t k = 0; k < r.cases.size(); ++k)
    if (r.cases[k].close_pair) {
      const host::CampaignCase& c = r.cases[k];
      std::printf("  two modes %.3f Hz apart (case %zu): model", c.min_gap_hz, k + 1);
      for (int j = 0; j < c.experiment.model.modal.lambda; ++j)
        std::printf(" %.4f", c.experiment.model.modal.frequencies_hz[j]);
      std::printf(", pencil");
      for (const host::EstimatedMode& m : c.pencil.modes) std::printf(" %.4f", m.frequency_hz);
      std::printf(", fft");
      for (const host::EstimatedMode& m : c.fft.modes) std::printf(" %.4f", m.frequency_hz);
      std::printf(" Hz\n");
    }
}

// One robot's campaign: its JSON (and its text, unless --json).
host::Error run_robot_campaign(const CampaignOptions& o, const std::string& path, CampaignFigure& g,
                               nlohmann::json& jr) {
  Robot robot;
  host::CampaignSettings s;
  if (const host::Error e = experiment_settings(path, o.ea, o.duration, o.rate, o.noise_mm, o.displacement_mm, o.seed,
                                                robot, s.experiment))
    return e;
  s.equilibria = o.equilibria;
  s.seed = o.seed;
  host::Result<host::CampaignResult> ran = host::run_campaign(robot, s);
  if (!ran) return {ran.error().status, path + ": " + ran.error().message + ": " + status_message(ran.error().status)};
  const host::CampaignResult& r = *ran;
  jr["robot"] = robot.name;
  jr["equilibria"] = static_cast<int>(r.cases.size());
  jr["ea"] = s.experiment.plant.ea;
  jr["modes"] = campaign_modes_json(r);
  nlohmann::json cases = nlohmann::json::array();
  for (const host::CampaignCase& c : r.cases) cases.push_back(campaign_case_json(robot, c, g));
  jr["cases"] = cases;
  if (!o.out.json) print_campaign_text(o, robot, s, r);
  return host::Error::ok();
}

int run_campaign_command(const CampaignOptions& o) {
  nlohmann::json all = nlohmann::json::array();
  CampaignFigure g;
  for (const std::string& path : o.robots) {
    nlohmann::json jr;
    if (const host::Error e = run_robot_campaign(o, path, g, jr)) return fail(o.out, e);
    all.push_back(jr);
  }
  if (!o.experiments_out.empty()) {
    if (const host::Error e =
            host::write_file_atomic(o.experiments_out, nlohmann::json{{"rows", g.experiment_rows}}.dump(1) + "\n"))
      return fail(o.out, e);
    if (!o.out.json) std::printf("wrote %s (for cdpr ident)\n", o.experiments_out.c_str());
  }
  if (!o.plot.empty()) {
    PlotSpec fig;
    fig.title = "Modelled and estimated natural frequencies, simulated Section V (cf. the paper's Fig. 5)";
    fig.x_label = "experiment";
    fig.y_label = "frequency (Hz)";
    g.model.points = g.pencil.points = g.fft.points = true;
    g.model.color = "rgb 'black'";
    g.pencil.color = "rgb '#d62728'";
    g.fft.color = "rgb '#1f77b4'";
    fig.series = {g.model, g.pencil, g.fft};
    if (const host::Error e = write_png_plot(o.plot, fig)) return fail(o.out, e);
    if (!o.out.json) std::printf("wrote %s\n", o.plot.c_str());
  }
  if (o.out.json) {
    nlohmann::json j;
    j["status"] = "ok";
    j["error"] = "";
    j["robots"] = all;
    std::printf("%s\n", j.dump(2).c_str());
  }
  return 0;
}

void add_record_options(CLI::App* cmd, double& duration, double& rate, double& noise_mm, double& displacement_mm,
                        double& ea, std::uint64_t& seed) {
  cmd->add_option("--duration", duration, "record length (s)")->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  cmd->add_option("--rate", rate, "sampling rate (Hz)")->check(CLI::Range(1.0, 10000.0))->capture_default_str();
  cmd->add_option("--noise-mm", noise_mm, "sigma of each marker coordinate (mm)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--displacement-mm", displacement_mm, "largest marker displacement at the release (mm)")
      ->check(CLI::Range(0.001, 100.0))
      ->capture_default_str();
  cmd->add_option("--ea", ea, "the cables' axial stiffness E*A (N; default: the robot file's sim section)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", seed, "the release's mix of modes and the noise")->capture_default_str();
}

}  // namespace

void add_estimate_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<EstimateOptions>();
  CLI::App* cmd =
      app.add_subcommand("estimate", "natural frequencies, damping and mode shapes from an oscillation record (CSV)");
  cmd->add_option("--csv", o->csv,
                  "the record: a Vicon Nexus trajectories export, an OptiTrack Motive CSV, a Qualisys TSV, or a "
                  "header row with time (s) in the first column and channels after (detected)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--max-gap", o->max_gap, "the longest run of unseen marker frames filled (s); longer ones never")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--method", o->method, "pencil (matrix pencil + Ceres fit) or fft (the paper's eq. 56-59)")
      ->check(CLI::IsMember({"pencil", "fft"}))
      ->capture_default_str();
  cmd->add_option("--max-modes", o->max_modes, "at most this many modes")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  cmd->add_flag("--decays", o->decays,
                "a record of several pushes: cut into its free decays (contact left out), the small-amplitude "
                "frequency per mode with an uncertainty that covers the scatter between decays");
  cmd->add_option("--robot", o->robot, "with --decays: the robot file, whose free coordinates count the modes")
      ->check(CLI::ExistingFile);
  cmd->add_option("--window", o->window, "with --decays: about the longest period (s), the push finder's averaging")
      ->check(CLI::Range(0.05, 100.0))
      ->capture_default_str();
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run_estimate(*o); });

  auto x = std::make_shared<ExperimentOptions>();
  CLI::App* ex =
      app.add_subcommand("experiment", "a free-oscillation experiment on the simulated robot, written as a CSV record");
  ex->add_option("--robot", x->robot, "robot file (YAML)")->required()->check(CLI::ExistingFile);
  auto* pose = ex->add_option("--pose", x->pose, "x y z e1 e2 e3: the equilibrium with the controlled coordinates held")
                   ->expected(6);
  auto* lengths =
      ex->add_option("--lengths", x->lengths, "cable lengths l1 .. ln (m) held by the winches")->expected(1, 5);
  pose->excludes(lengths);
  ex->add_option("--guess", x->guess, "initial pose for --lengths")->expected(6)->needs(lengths);
  ex->add_option("--csv", x->csv, "the record to write")->required();
  ex->add_option("--format", x->format, "csv (t, m1_x, ...) or a Vicon Nexus trajectories export (nexus, nexus-tab)")
      ->check(CLI::IsMember({"csv", "nexus", "nexus-tab"}))
      ->capture_default_str();
  ex->add_option("--gaps", x->gaps, "nexus: runs of 1-5 frames in which a random marker is not seen")
      ->check(CLI::Range(0, 100000));
  ex->add_option("--swaps", x->swaps, "nexus: one-frame label swaps of two markers")->check(CLI::Range(0, 100000));
  ex->add_option("--pushes", x->pushes,
                 "a hand-excited record: the platform pushed N times (a force held 1.1 s, released, 6 s free), "
                 "each about --displacement-mm (--duration unused)")
      ->check(CLI::Range(0, 1000));
  add_record_options(ex, x->duration, x->rate, x->noise_mm, x->displacement_mm, x->ea, x->seed);
  ex->add_flag("--json", x->out.json, "machine-readable output");
  ex->callback([x, &exit_code] {
    if (x->pose.empty() && x->lengths.empty()) {
      exit_code = fail(x->out, {Status::kInvalidArgument, "give --pose or --lengths"});
      return;
    }
    exit_code = run_experiment(*x);
  });

  auto c = std::make_shared<CampaignOptions>();
  CLI::App* ca = app.add_subcommand("campaign",
                                    "the paper's Section V on the simulated robot: experiments at many equilibria, "
                                    "both estimators against the model (Tables 3-4, Fig. 5)");
  ca->add_option("--robot", c->robots, "robot file(s) (YAML), one campaign each")
      ->required()
      ->check(CLI::ExistingFile)
      ->expected(1, 5);
  ca->add_option("--equilibria", c->equilibria, "equilibria per robot")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  add_record_options(ca, c->duration, c->rate, c->noise_mm, c->displacement_mm, c->ea, c->seed);
  ca->add_option("--plot", c->plot, "PNG: model and estimated frequencies per experiment (Fig. 5)");
  ca->add_option("--experiments-out", c->experiments_out, "JSON: the pencil's estimates as experiments for cdpr ident");
  ca->add_flag("--json", c->out.json, "machine-readable output");
  ca->callback([c, &exit_code] { exit_code = run_campaign_command(*c); });
}

}  // namespace cdpr::cli
