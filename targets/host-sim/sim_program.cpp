#include "sim_program.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cdpr/bus/bus_load.hpp"
#include "cdpr/host/app/lcm_session.hpp"
#include "cdpr/host/app/run_setup.hpp"
#include "cdpr/host/app/runner.hpp"
#include "cdpr/host/exit_code.hpp"
#include "cdpr/host/io/atomic_file.hpp"
#include "cdpr/host/sim/simulation.hpp"
#ifdef CDPR_WITH_CALIBRATION
#include "cdpr/host/calibration/calibration_run.hpp"
#endif

namespace cdpr::host {
namespace {

using control::EventCode;

// What one move did on the plant (its prediction is its check). Its residual is the one cdpr plan and
// tune report (kResidualDefinition): per free coordinate, the peak of |free coordinate - its value at
// the goal| over the --hold window after arrival; the goal's value is the planned equilibrium's
// (Plan::goal, P's pose), for the plant as for the generator (it was half the peak-to-peak here).
struct MoveRun {
  const PreparedMove* prepared = nullptr;
  bool by_command = false;                  // it came over LCM (COMMAND), not from --to
  double started = -1.0, completed = -1.0;  // s, simulated (completed: holding again, goal or not)
  double stopped = -1.0;                    // s into the move when a shaped stop began (-1: none)
  VecF<double> residual;                    // the plant's, per free coordinate (kResidualDefinition)
  VecN<double> min_tension;
  int slack_events = 0;
  double slack_time[kMaxCables] = {};
  std::vector<std::pair<int, double>> slacks;  // cable, when
};

// The loop's hooks: each goal once the last one's window after arrival is over; per move its
// statistics, the goals of --to and those that came over LCM (the command listener's last submitted
// move, taken when it starts).
class MoveRecorder final : public RunHooks {
 public:
  // `also`: another program part in the loop (the calibration's recorder), told everything.
  MoveRecorder(Simulation& sim, const RunSetup& s, double hold, const LcmSession& lcm, RunHooks* also = nullptr)
      : sim_(sim), setup_(s), hold_(hold), lcm_(lcm), also_(also) {
    for (const auto& m : s.moves) {
      runs_.emplace_back();
      runs_.back().prepared = m.get();
    }
  }
  void on_event(double t, const control::Event& e) override {
    if (also_) also_->on_event(t, e);
    if (e.code == EventCode::kMoveStarted && lcm_.commands_submitted() > commands_seen_) begin_command_move();
    if (!current_) return;
    if (e.code == EventCode::kMoveStarted) current_->started = t;
    if (e.code == EventCode::kStopStarted) current_->stopped = e.at;
    if (e.code == EventCode::kMoveCompleted) {
      current_->completed = t;
      window_end_ = t + (current_->prepared->hold >= 0 ? current_->prepared->hold : hold_);
    }
  }
  void after_process(double t) override {
    if (also_) also_->after_process(t);
    if (!current_) return;
    const int n = setup_.robot().n;
    if (current_->completed >= 0 && t <= window_end_) {
      const Vec6<double> p = sim_.plant().pose();
      const Vec6<double>& goal = current_->prepared->move.plan().goal;
      for (int j = 0; j < 6 - n; ++j) {
        const int c = setup_.controlled.free_at(j);
        current_->residual[j] = std::fmax(current_->residual[j], std::fabs(p[c] - goal[c]));
      }
    }
    if (current_->completed < 0 || t <= window_end_) {  // the move's statistics so far
      const SimulationStats& s = sim_.stats();
      current_->min_tension = s.min_tension;
      for (int i = 0; i < n; ++i) current_->slack_time[i] = s.slack_time[i];
      current_->slack_events = s.slack_events;
    }
    const Plant& plant = sim_.plant();
    for (; slack_seen_ < plant.slack_count() && slack_seen_ < Plant::kMaxSlackEvents; ++slack_seen_)
      current_->slacks.emplace_back(plant.slack_event(slack_seen_).cable, plant.slack_event(slack_seen_).time);
  }
  bool may_submit(double t) override {
    return (!current_ || (current_->completed >= 0 && t > window_end_)) && (!also_ || also_->may_submit(t));
  }
  void submitted(std::size_t k, double t) override {
    if (also_) also_->submitted(k, t);
    begin(runs_[k]);
  }
  // In the order they started (those that never did last).
  std::vector<const MoveRun*> runs() const {
    std::vector<const MoveRun*> out;
    for (const MoveRun& r : runs_) out.push_back(&r);
    std::stable_sort(out.begin(), out.end(), [](const MoveRun* a, const MoveRun* b) {
      return a->started >= 0 && (b->started < 0 || a->started < b->started);
    });
    return out;
  }

 private:
  void begin(MoveRun& r) {
    current_ = &r;
    current_->residual = VecF<double>::Zero(6 - setup_.robot().n);
    sim_.reset_stats();
    slack_seen_ = sim_.plant().slack_count();
  }
  // A move the listener submitted in this cycle: its own record (the law as planned, never forced).
  void begin_command_move() {
    commands_seen_ = lcm_.commands_submitted();
    const control::CheckedMove* move = lcm_.last_command_move();
    if (!move) return;
    command_moves_.emplace_back();
    PreparedMove& pm = command_moves_.back();
    pm.move = *move;
    pm.law = law_kind_name(lcm_.last_command_law());
    runs_.emplace_back();
    runs_.back().prepared = &pm;
    runs_.back().by_command = true;
    begin(runs_.back());
  }

  Simulation& sim_;
  const RunSetup& setup_;
  double hold_;
  const LcmSession& lcm_;
  RunHooks* also_;
  std::deque<MoveRun> runs_;                // a deque: current_ stays valid as moves are added
  std::deque<PreparedMove> command_moves_;  // the moves that came over LCM
  std::uint64_t commands_seen_ = 0;
  MoveRun* current_ = nullptr;
  double window_end_ = -1.0;
  int slack_seen_ = 0;
};

// Which robot each number comes from: the model (--robot: the controller, the planner, the
// predictions) and the plant (--plant-robot: the plant and the drives; else the same robot).
struct Robots {
  std::string model_file, plant_file;  // plant_file empty: the model's
  std::string model_name, plant_name;
  PlantSettings plant;  // the plant's settings: its robot file's sim section, then the options
  bool differ() const { return !plant_file.empty(); }
  std::string plant_label() const { return differ() ? "plant (" + plant_name + ")" : "plant"; }
};

// --plant-robot's file: the plant's own sim section, with the plant options given on the command line.
Result<RobotFile> load_plant_robot(const std::string& path, const RunRequest& request) {
  auto loaded = load_robot_file(path);
  if (!loaded) return loaded.error();
  for (const std::string& w : loaded->warnings) std::fprintf(stderr, "warning: %s: %s\n", path.c_str(), w.c_str());
  if (request.plant) {
    if (Error e = request.plant(loaded->sim)) return e;
  }
  return loaded;
}

nlohmann::json move_json(const RunSetup& s, const MoveRun& r) {
  const int n = s.robot().n;
  const PreparedMove& pm = *r.prepared;
  const TensionPrediction& p = pm.move.report().tensions;
  nlohmann::json m;
  m["law"] = pm.law;
  m["source"] = r.by_command ? "command" : "options";  // over LCM, or --to
  m["started_at"] = r.started >= 0 ? nlohmann::json(r.started) : nlohmann::json();
  m["forced"] = pm.forced;
  if (pm.forced) m["refusal"] = pm.refusal;
  m["duration"] = pm.move.plan().motion.duration();
  m["completed"] = r.completed >= 0 && r.stopped < 0;  // it reached its goal
  m["stopped_at"] = r.stopped >= 0 ? nlohmann::json(r.stopped) : nlohmann::json();
  nlohmann::json free = nlohmann::json::array(), predicted = nlohmann::json::array(),
                 measured = nlohmann::json::array();
  for (int j = 0; j < 6 - n; ++j) {
    free.push_back(coordinate_name(s.controlled.free_at(j)));
    predicted.push_back(p.residual_amplitude[j]);
    // A move stopped along its path never arrives: its plant residual is no number (null).
    const bool arrived = r.completed >= 0 && r.stopped < 0 && r.residual.size() == 6 - n;
    measured.push_back(arrived ? nlohmann::json(r.residual[j]) : nlohmann::json());
  }
  m["free_coordinates"] = free;
  m["residual_definition"] = kResidualDefinition;
  m["residual_predicted"] = predicted;
  m["residual_plant"] = measured;
  nlohmann::json tp = nlohmann::json::array(), tm = nlohmann::json::array(), st = nlohmann::json::array();
  nlohmann::json tr = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    tp.push_back(p.min_tension[i]);
    tr.push_back(p.rigid_min_tension.size() == n ? p.rigid_min_tension[i] : 0.0);
    tm.push_back(r.min_tension.size() == n ? r.min_tension[i] : 0.0);
    st.push_back(r.slack_time[i]);
  }
  m["min_tension_predicted"] = tp;  // what the move was judged by: elastic unless --rigid-prediction
  m["min_tension_rigid"] = tr;
  m["prediction"] = p.elastic ? "elastic" : "rigid";
  m["axial_hz"] = {p.axial_hz_min, p.axial_hz_max};
  m["min_tension_plant"] = tm;
  m["slack_time"] = st;
  nlohmann::json sl = nlohmann::json::array();
  for (const auto& [cable, when] : r.slacks) sl.push_back({{"cable", s.robot().cables[cable].name}, {"t", when}});
  m["slack_events"] = sl;
  // What the master will compare (the newest target against the position the drive reported), as the
  // dry run predicts it, beside each window (m).
  const control::MoveReport& report = pm.move.report();
  nlohmann::json fp = nlohmann::json::array(), fw = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    fp.push_back(report.peaks.following[i]);
    fw.push_back(report.following.window[i]);
  }
  m["following_error_predicted"] = fp;
  m["following_window"] = fw;
  return m;
}

void print_move(const RunSetup& s, size_t k, const MoveRun& r, const nlohmann::json& m, double hold,
                const std::string& plant) {
  const int n = s.robot().n;
  const PreparedMove& pm = *r.prepared;
  const bool elastic = pm.move.report().tensions.elastic;
  char how[96] = "";
  if (r.stopped >= 0)
    std::snprintf(how, sizeof how, ": stopped along its path %.3f s into it", r.stopped);
  else if (r.completed < 0)
    std::snprintf(how, sizeof how, ": not completed");
  std::printf("\nmove %zu (%s%s%s, %.3f s)%s\n", k + 1, pm.law.c_str(), pm.forced ? ", forced" : "",
              r.by_command ? ", by command" : "", pm.move.plan().motion.duration(), how);
  if (pm.forced) std::printf("  the planner refused it: %s\n", pm.refusal.c_str());
  std::printf("  residual (%s, over %.1f s): generator", kResidualDefinition, hold);
  const auto& free = m["free_coordinates"];
  for (int j = 0; j < 6 - n; ++j)
    std::printf(" %s %.4f", free[j].get<std::string>().c_str(), m["residual_predicted"][j].get<double>());
  std::printf("; %s", plant.c_str());
  for (int j = 0; j < 6 - n; ++j)
    if (m["residual_plant"][j].is_null())
      std::printf(" %s -", free[j].get<std::string>().c_str());
    else
      std::printf(" %s %.4f", free[j].get<std::string>().c_str(), m["residual_plant"][j].get<double>());
  if (r.stopped >= 0 || r.completed < 0) std::printf(" (it did not arrive at its goal)");
  std::printf("\n  minimum tension: predicted (%s)", elastic ? "elastic cables" : "rigid cables");
  for (int i = 0; i < n; ++i) std::printf(" %.2f", m["min_tension_predicted"][i].get<double>());
  if (elastic) {
    std::printf(" N; rigid");
    for (int i = 0; i < n; ++i) std::printf(" %.2f", m["min_tension_rigid"][i].get<double>());
  }
  std::printf(" N; %s", plant.c_str());
  for (int i = 0; i < n; ++i) std::printf(" %.2f", m["min_tension_plant"][i].get<double>());
  std::printf(" N\n  slack in the %s: ", plant.c_str());
  if (r.slacks.empty()) std::printf("none\n");
  for (int i = 0; i < n; ++i) {
    if (r.slack_time[i] <= 0) continue;
    double first = 0.0;
    for (const auto& sl : r.slacks)
      if (sl.first == i) {
        first = sl.second;
        break;
      }
    std::printf("cable %s %.0f ms (first at %.3f s)  ", s.robot().cables[i].name, r.slack_time[i] * 1e3, first);
  }
  if (!r.slacks.empty()) std::printf("\n");
  std::printf("  following error predicted (mm; window):");
  for (int i = 0; i < n; ++i)
    std::printf(" %.1f (%.1f)", m["following_error_predicted"][i].get<double>() * 1e3,
                m["following_window"][i].get<double>() * 1e3);
  std::printf("\n");
}

// The summary: the plant beside the prediction, per move; JSON to `json_path` if given.
Error summarise(const RunSetup& s, const Robots& robots, const Simulation& sim, const MoveRecorder& rec,
                const RunOutcome& r, LcmSession& lcm, const SimOptions& o, const nlohmann::json* calibration) {
  const PlantSettings& ps = robots.plant;
  const Plant& plant = sim.plant();
  const double simulated = sim.time();
  nlohmann::json out;
  out["robot"] = robots.model_name;  // the controller's, the planner's, the predictions'
  out["robot_file"] = robots.model_file;
  out["plant_robot"] = robots.plant_name;  // the plant's and the drives': residual_plant, min_tension_plant
  out["plant_robot_file"] = robots.differ() ? robots.plant_file : robots.model_file;
  out["plant"] = {{"ea", ps.ea},
                  {"cable_damping", ps.cable_damping},
                  {"linear_damping", ps.linear_damping},
                  {"angular_damping", ps.angular_damping},
                  {"omega_max", plant.omega_max()},
                  {"step", plant.step_size()},
                  {"substeps", plant.substeps()}};
  out["period_us"] = s.config.master.sync_period_us;
  if (s.config.master.torque) {  // --torque: each drive's 0x6077 as the master last read it
    nlohmann::json torque = nlohmann::json::array();
    for (int i = 0; i < s.robot().n; ++i) torque.push_back(sim.controller().master().drive(i).torque_permille);
    out["torque_permille"] = torque;
  }
  out["simulated_s"] = simulated;
  out["wall_s"] = r.wall_s;
  out["speed"] = simulated / r.wall_s;
  Telemetry& t = lcm.telemetry();
  out["telemetry"] = {{"published", t.published()}, {"dropped", t.dropped()}, {"waits", t.waits()}};
  nlohmann::json moves = nlohmann::json::array();
  int slack_total = 0;
  const std::vector<const MoveRun*> runs = rec.runs();
  for (size_t k = 0; k < runs.size(); ++k) {
    const nlohmann::json m = move_json(s, *runs[k]);
    print_move(s, k, *runs[k], m, o.hold, robots.plant_label());
    slack_total += runs[k]->slack_events;
    moves.push_back(m);
  }
  out["moves"] = moves;
  // The drives' peak following error over the run, as the master measured it (m).
  nlohmann::json following = nlohmann::json::array();
  std::printf("\npeak following error in the simulated drives (mm):");
  for (int i = 0; i < s.robot().n; ++i) {
    const double per_metre = std::fabs(s.config.master.drive[i].winch.counts_per_metre());
    following.push_back(static_cast<double>(r.peak_following[i]) / per_metre);
    std::printf(" %.1f", following.back().get<double>() * 1e3);
  }
  std::printf("\n");
  out["peak_following_error"] = following;
  if (calibration) out["calibration"] = *calibration;
  out["slack_events"] = slack_total;
  out["status"] = r.trouble ? "fault" : (slack_total > 0 ? "slack" : "ok");
  std::printf("\nsimulated %.2f s in %.2f s of wall time (%.0fx real time); %llu messages published, %llu dropped\n",
              simulated, r.wall_s, simulated / r.wall_s, static_cast<unsigned long long>(t.published()),
              static_cast<unsigned long long>(t.dropped()));
  if (!o.json_path.empty()) return write_file_atomic(o.json_path, out.dump(2) + "\n");
  return Error::ok();
}

// A simulation that cannot start as asked (host/exit_code.hpp: 2, or 3 for a bus not up yet).
int fail(const Error& e) {
  std::fprintf(stderr, "error: %s\n", e.message.c_str());
  return exit_status(e.status, When::kStarting);
}

void print_setup(const ProgramOptions& o, const Robots& robots, const Plant& plant) {
  const PlantSettings& p = robots.plant;
  if (robots.differ())
    std::printf("model (controller, planner, predictions): %s (%s); plant and drives: %s (%s)\n",
                robots.model_name.c_str(), robots.model_file.c_str(), robots.plant_name.c_str(),
                robots.plant_file.c_str());
  std::printf(
      "plant: EA %.3g N, cable damping %.3f, platform damping %.3g N s/m, %.3g N m s/rad; stiffest mode %.1f Hz, "
      "RK4 step %.1f us (%d per control period)\n",
      p.ea, p.cable_damping, p.linear_damping, p.angular_damping, plant.omega_max() / (2 * kPi),
      plant.step_size() * 1e6, plant.substeps());
  std::printf("bus: %s; LCM: %s; log: %s\n", o.can_interface.empty() ? "in-process loopback" : o.can_interface.c_str(),
              o.lcm.no_lcm ? "off" : (o.lcm.url + ", channels " + o.lcm.prefix + "*").c_str(),
              o.lcm.log_path.empty() ? "none" : o.lcm.log_path.c_str());
}

}  // namespace

int run_simulation(const ProgramOptions& options, const SimOptions& so) {
  ProgramOptions o = options;
  RunRequest request;
#ifdef CDPR_WITH_CALIBRATION
  CalibrationRun calibration;
  if (o.calibration.enabled) {
    if (Error e = calibration.configure(o.calibration, o.robot_file)) return fail(e);
    o.torque = true;  // the drives measure: their torque in TPDO1
    request.goals = [&](const RunSetup& s, std::vector<GoalSpec>& goals) {
      return calibration.goals(s, request, goals);
    };
  }
#endif
  request.hold_time = so.hold;
  request.min_tension = so.min_tension;
  request.force = so.force;
  request.plant = [&](PlantSettings& p) -> Error {  // given on the command line, they override the robot file
    if (so.ea_given) p.ea = so.ea;
    if (so.damping_given) p.cable_damping = so.cable_damping;
    if (so.platform_damping.size() == 2) {
      p.linear_damping = so.platform_damping[0];
      p.angular_damping = so.platform_damping[1];
    }
    if (const Error e = check_plant_settings(p)) return make_error(e.status, "plant: " + e.message);
    return Error::ok();
  };
  if (Error e = refuse_output_onto_input({"--json", so.json_path},
                                         {{"--robot", o.robot_file}, {"--plant-robot", so.plant_robot_file}}, false))
    return fail(e);
  auto setup = prepare_run(o, request);
  if (!setup) return fail(setup.error());
  const RunSetup& s = **setup;
  Robots robots{o.robot_file, so.plant_robot_file, s.robot().name, s.robot().name, s.plant};
  std::optional<RobotFile> plant_file;
  if (robots.differ()) {
    auto loaded = load_plant_robot(so.plant_robot_file, request);
    if (!loaded) return fail(loaded.error());
    plant_file = std::move(*loaded);
    robots.plant_name = plant_file->robot.name;
    robots.plant = plant_file->sim;
  }
  // The simulation: the bus, the drives at the start lengths, the plant at rest on its elastic cables.
  SimulationConfig sc;
  sc.controller = s.config;
  sc.plant = robots.plant;
  sc.plant_robot = plant_file ? &plant_file->robot : nullptr;
  sc.drives = simulated_drive_settings(o);
  sc.can_interface = o.can_interface;
  auto sim = std::make_unique<Simulation>();
  if (Error e = sim->init(s.robot(), sc, s.start_pose, s.start_lengths)) return fail(e);
  LcmSession lcm;
  TelemetryConfig tc;
  tc.block_when_full = !so.realtime;
  const control::ControllerConfig& c = s.config;
  tc.bus_load = bus::bus_load(bus::BusConfig{s.robot().n, o.rate, 1e6, false, 1000.0 / c.master.heartbeat_period_ms,
                                             1000.0 / c.master.master_heartbeat_ms, c.master.torque},
                              0.7)
                    .load;
  if (Error e = lcm.start(s, o.lcm, o.quiet, tc)) return fail(e);
  sim->set_observer(lcm.observer());
  if (!o.quiet) print_setup(o, robots, sim->plant());
  const std::atomic<bool>& stop = install_stop_signals();
  SimulatedClock clock(c.master.sync_period_us, sc.start_us, so.realtime);
  RunPolicy policy;
  policy.duration = o.duration;
  policy.end_when_done = true;
  policy.end_without_goals = !lcm.commands();
  policy.stop_on_fault = true;
  policy.bring_up_timeout = 5.0;
  policy.shutdown_cycles = 3;
  RunHooks* also = nullptr;
#ifdef CDPR_WITH_CALIBRATION
  if (o.calibration.enabled) also = &calibration.start(s, sim->controller(), nullptr);
#endif
  MoveRecorder recorder(*sim, s, so.hold, lcm, also);
  const RunOutcome r = run_loop(*sim, clock, s.checked_moves(), policy, recorder, stop);
  if (r.cycle_status != Status::kOk)
    std::fprintf(stderr, "error: the plant left the workspace at t = %.3f s\n", sim->plant().time());
  if (r.bring_up_timed_out) std::fprintf(stderr, "error: the drives did not come up within 5 s\n");
  lcm.stop();
  nlohmann::json calibrated;
  bool calibration_failed = false;
#ifdef CDPR_WITH_CALIBRATION
  if (o.calibration.enabled && r.cycle_status == Status::kOk && !r.trouble) {
    if (Error e = calibration.finish(s, calibrated)) {
      std::fprintf(stderr, "error: %s\n", e.message.c_str());
      calibration_failed = true;
    }
  }
#endif
  const Error written = summarise(s, robots, *sim, recorder, r, lcm, so, calibrated.is_null() ? nullptr : &calibrated);
  // An output not written whole (a full disk, EIO) is a failed run (exit 1), whatever the plant did.
  for (const Error& e : {lcm.telemetry().output_error(), written})
    if (e) {
      std::fprintf(stderr, "error: %s\n", e.message.c_str());
      return exit_status(e.status);
    }
  // A slack cable is a result of the simulation (in the summary), not a failure of the program.
  return exit_status(r.trouble || calibration_failed ? ExitCode::kRefused : ExitCode::kDone);
}

}  // namespace cdpr::host
