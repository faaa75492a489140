// cdpr-sim: the host simulation. The same control::WinchController as winch-controller, on the
// loopback bus (or a real SocketCAN interface: --can vcan0) with simulated CiA 402 drives, driving
// the elastic 6-DoF plant (host/sim/plant.hpp), in one deterministic lock-step loop:
//   controller step → bus → drives → plant substeps (the plant reads the drives at every substep).
// As fast as possible by default; --realtime paces it to the wall clock. Telemetry and commands over
// LCM (lcm-spy watches it; --lcm-url, channels CDPR_SIM_*), and/or the program's own LCM log
// (--log, stamped with simulated time: byte-for-byte repeatable). Goals from --to, or over LCM.
// At the end: per move, the residual oscillation after arrival measured on the plant beside the
// generator's prediction, the minimum tensions, and the slack events.
// Exit status: 0 done (slack cables in the plant are reported, not failures); 1 a fault or a refusal at
// run time; 2 refused before any motion, or bad options.
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cdpr/host/can/can_port.hpp"
#include "cdpr/host/can/socketcan_port.hpp"
#include "cdpr/bus/bus_load.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/control/event_text.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/telemetry.hpp"
#include "cdpr/host/lcm/move_options.hpp"
#include "cdpr/host/sim/drive_options.hpp"
#include "cdpr/host/lcm/telemetry_options.hpp"
#include "cdpr/host/sim/drive_simulator.hpp"
#include "cdpr/host/sim/plant.hpp"
#include "cdpr/host/sim/simulation.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

using cdpr::Status;
using cdpr::control::ControllerState;

// What one move did: the prediction (its check) and the plant.
struct MoveRun {
  std::string law;
  cdpr::control::CheckedMove move;
  bool forced = false;           // refused by its check, run anyway (--force)
  std::string refusal;           // why the real check refused it
  double started = -1.0, completed = -1.0;  // s, simulated (completed: holding again, goal or not)
  double stopped = -1.0;                     // s into the move when a shaped stop began (-1: none)
  cdpr::VecF<double> low, high;  // the plant's free coordinates in the window after arrival
  cdpr::VecN<double> min_tension;
  int slack_events = 0;
  double slack_time[cdpr::kMaxCables] = {};
  std::vector<std::pair<int, double>> slacks;  // cable, when
};

double half_range(const cdpr::VecF<double>& low, const cdpr::VecF<double>& high, int j) {
  return high[j] >= low[j] ? 0.5 * (high[j] - low[j]) : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cdpr-sim: the host simulation: the controller, simulated CiA 402 drives and an elastic 6-DoF plant, "
               "in lock-step; telemetry and commands over LCM"};
  std::string robot_file, can_interface;
  std::string json_path;
  cdpr::host::MoveOptions move;
  cdpr::host::TelemetryOptions lcm = cdpr::host::TelemetryOptions::for_simulation();
  lcm.prefix = cdpr::host::kSimulationPrefix;
  std::vector<double> from;
  std::vector<std::vector<double>> to_groups;
  double rate = 1000.0, duration = 0.0, hold = 2.0, min_tension = 1.0;
  double max_speed = 1.5, max_accel = 10.0;
  double ea = 0.0, cable_damping = 0.0;
  cdpr::host::SimulatedDriveSettings drive_settings;
  std::vector<double> platform_damping;
  bool realtime = false, force = false, quiet = false, rigid_prediction = false;
  app.add_option("--robot", robot_file, "robot file (YAML); its optional sim section sets the plant")->required()->check(CLI::ExistingFile);
  app.add_option("--from", from, "the pose the platform starts at (x y z e1 e2 e3; its controlled coordinates)")->expected(6)->required();
  app.add_option("--to", to_groups, "goals in sequence, 6 numbers each (repeat --to)")->expected(6, 600);
  cdpr::host::add_move_options(app, move);
  app.add_option("--hold", hold, "seconds after each arrival before the next goal (the residual window)")->capture_default_str();
  app.add_option("--min-tension", min_tension, "refuse a move whose predicted tension falls below this (N)")->capture_default_str();
  app.add_flag("--force", force, "run a move the planner refuses for its tensions (the plant shows why)");
  app.add_flag("--rigid-prediction", rigid_prediction,
               "judge tensions with rigid cables (the paper's model) instead of the plant's elastic ones");
  app.add_option("--rate", rate, "control rate (Hz)")->check(cdpr::host::finite_range(50.0, 4000.0))->capture_default_str();
  app.add_option("--duration", duration, "simulated seconds (0: until the goals are done); a move still running then stops along its path first")->check(cdpr::host::finite_range(0.0, cdpr::host::bounds::kMaxDuration))->capture_default_str();
  app.add_option("--max-cable-speed", max_speed, "winch limit (m/s)")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--max-cable-accel", max_accel, "winch limit (m/s^2)")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--ea", ea, "cables' axial stiffness E*A (N); default: the robot file's sim section, else 1e5");
  app.add_option("--cable-damping", cable_damping, "damping ratio of each cable's axial mode; default 0.05");
  app.add_option("--platform-damping", platform_damping, "structural damping: linear (N s/m) angular (N m s/rad)")->expected(2);
  cdpr::host::add_simulated_drive_options(app, drive_settings);
  app.add_option("--can", can_interface, "SocketCAN interface for the controller and the simulated drives (default: loopback)");
  cdpr::host::add_telemetry_options(app, lcm, "write the program's own LCM log (simulated time stamps)",
                                    "SETPOINT, DRIVES, PLANT rate (Hz)");
  app.add_flag("--realtime", realtime, "pace the simulation to the wall clock");
  app.add_option("--json", json_path, "write the summary as JSON");
  app.add_flag("--quiet", quiet, "no event lines (the summary is still printed)");
  CLI11_PARSE(app, argc, argv);

  const auto loaded = cdpr::host::load_robot_file(robot_file);
  if (!loaded) {
    std::fprintf(stderr, "error: %s\n", loaded.error().message.c_str());
    return 2;
  }
  for (const std::string& w : loaded->warnings) std::fprintf(stderr, "warning: %s: %s\n", robot_file.c_str(), w.c_str());
  if (!loaded->winch_given)
    std::fprintf(stderr, "warning: %s: a cable has no winch entry: the simulated drives use the defaults (node id = "
                         "cable index + 1, drum radius 0.02 m, 4096 counts per turn)\n", robot_file.c_str());
  const cdpr::Robot& robot = loaded->robot;
  const int n = robot.n;
  cdpr::host::PlantSettings sim = loaded->sim;
  // Given on the command line, they override the robot file (and are checked like it).
  if (app.count("--ea")) sim.ea = ea;
  if (app.count("--cable-damping")) sim.cable_damping = cable_damping;
  if (platform_damping.size() == 2) {
    sim.linear_damping = platform_damping[0];
    sim.angular_damping = platform_damping[1];
  }
  if (const std::string problem = cdpr::host::check_plant_settings(sim); !problem.empty()) {
    std::fprintf(stderr, "error: plant: %s\n", problem.c_str());
    return 2;
  }
  std::vector<cdpr::Vec6<double>> goals;
  {
    std::vector<double> flat;
    for (const auto& g : to_groups) flat.insert(flat.end(), g.begin(), g.end());
    if (flat.size() % 6 != 0) {
      std::fprintf(stderr, "error: --to takes goals of 6 numbers each, got %zu numbers\n", flat.size());
      return 2;
    }
    for (size_t k = 0; k < flat.size(); k += 6) goals.push_back(cdpr::Vec6<double>(&flat[k]));
  }

  // The controller, exactly as winch-controller configures it.
  cdpr::control::ControllerConfig config;
  config.master.drives = n;
  config.master.sync_period_us = static_cast<std::uint32_t>(std::lround(1e6 / rate));
  for (int i = 0; i < n; ++i) {
    config.master.drive[i].winch.params = robot.cables[i].winch;
    config.master.drive[i].winch.limits = cdpr::bus::WinchLimits{max_speed, max_accel};
  }
  const double period = config.master.sync_period_us * 1e-6;
  // The limits every move is checked against: the controller's (the simulation's controller takes
  // the same configuration).
  auto controller = std::make_unique<cdpr::control::WinchController>();
  if (controller->init(robot, config) != Status::kOk) {
    std::fprintf(stderr, "error: invalid drive configuration (node ids 1..127, distinct)\n");
    return 2;
  }
  cdpr::CoordinateSplit controlled;
  cdpr::default_controlled_split(n, controlled);
  cdpr::EquilibriumAnalysis start;
  if (const Status st = cdpr::analyse_at_controlled(robot, controlled, cdpr::Vec6<double>(from.data()), {}, start);
      st != Status::kOk) {
    std::fprintf(stderr, "error: --from is not a stable equilibrium with taut cables: %s\n", cdpr::status_message(st));
    return 2;
  }

  // How every goal is planned, from the options or over LCM.
  cdpr::host::MoveDefaults defaults;
  move.apply(defaults);
  defaults.min_tension = min_tension;
  defaults.hold_time = hold;
  defaults.control_period = period;
  // The planner assumes the cables the plant has (unless told to judge them rigid).
  if (!rigid_prediction) defaults.elasticity = cdpr::host::cable_elasticity(sim);

  // Every goal planned and checked before anything moves (each from where the last leaves the winches).
  std::vector<std::unique_ptr<MoveRun>> runs;
  int slack_seen = 0;
  std::vector<cdpr::host::PlanRecord> plans;
  cdpr::Vec6<double> at = start.pose;
  for (size_t k = 0; k < goals.size(); ++k) {
    if (cdpr::null_move(at, goals[k], controlled)) {
      std::printf("goal %zu: nothing to do: its controlled coordinates are where the platform is then (skipped)\n", k + 1);
      continue;
    }
    const cdpr::MoveRequest req = defaults.request(at, goals[k], controlled);
    auto run = std::make_unique<MoveRun>();
    run->law = move.law;
    cdpr::host::PlanRecord record;
    record.law = defaults.law;
    record.shaper = defaults.shaper;
    Status st = cdpr::plan_move(robot, req, record.plan, record.report);
    if (st == Status::kOk) st = cdpr::control::check_move(robot, controller->limits(), record.plan, run->move);
    record.check = run->move.report();
    if (st == Status::kSlackCable && force) {
      // Refused for its tensions; run anyway without that check (the winch limits still hold).
      run->forced = true;
      run->refusal = cdpr::host::refusal_text(robot, run->move.report());
      cdpr::Plan unchecked = record.plan;
      unchecked.min_tension = -1e300;
      st = cdpr::control::check_move(robot, controller->limits(), unchecked, run->move);
    }
    if (st != Status::kOk) {
      const std::string why = run->move.report().status == st
                                  ? cdpr::host::refusal_text(robot, run->move.report(), "--max-cable-speed", "--max-cable-accel")
                                  : cdpr::status_message(st);
      std::fprintf(stderr, "error: move %zu (%s) is refused before any motion: %s%s\n", k + 1, move.law.c_str(),
                   why.c_str(), st == Status::kSlackCable ? " (--force runs it anyway)" : "");
      return 2;
    }
    record.text = run->forced ? "refused: " + run->refusal + "; run anyway (--force)" : "accepted";
    plans.push_back(record);
    cdpr::EquilibriumAnalysis next;
    at = cdpr::analyse_at_lengths(robot, run->move.report().tensions.held_lengths, record.plan.goal, {}, next) == Status::kOk
             ? next.pose
             : record.plan.goal;
    runs.push_back(std::move(run));
  }

  // The simulation: the bus, the drives at the start lengths, the plant at rest on its elastic cables.
  cdpr::host::SimulationConfig sc;
  sc.controller = config;
  sc.plant = sim;
  sc.drives = drive_settings;
  sc.can_interface = can_interface;
  auto simulation = std::make_unique<cdpr::host::Simulation>();
  std::string error;
  if (!simulation->init(robot, sc, start.pose, start.lengths, error)) {
    std::fprintf(stderr, "error: %s\n", error.c_str());
    return 2;
  }
  const cdpr::host::Plant& plant = simulation->plant();
  cdpr::control::WinchController& ctl = simulation->controller();

  // Telemetry (LCM and/or the log), and commands over LCM.
  cdpr::host::TelemetryConfig tc;
  lcm.apply(tc);
  tc.block_when_full = !realtime;
  tc.print_events = !quiet;
  tc.control_period = period;
  tc.bus_load = cdpr::bus::bus_load(cdpr::bus::BusConfig{n, rate, 1e6, false, 1000.0 / config.master.heartbeat_period_ms,
                                                         1000.0 / config.master.master_heartbeat_ms}, 0.7).load;
  cdpr::host::Telemetry telemetry;
  if (!telemetry.start(tc, robot, error)) {
    std::fprintf(stderr, "error: %s\n", error.c_str());
    return 2;
  }
  cdpr::host::CommandListener listener;
  const bool commands = !lcm.no_lcm;
  if (commands) {
    if (!listener.start(telemetry, robot, ctl.limits(), defaults, error)) {
      std::fprintf(stderr, "error: %s\n", error.c_str());
      return 2;
    }
  }
  simulation->attach(&telemetry, commands ? &listener : nullptr);
  for (auto& p : plans) telemetry.publish_plan(p);
  telemetry.flush();  // the plans come first in the log, whatever the threads do
  if (!quiet) {
    std::printf("plant: EA %.3g N, cable damping %.3f, platform damping %.3g N s/m, %.3g N m s/rad; stiffest mode %.1f Hz, "
                "RK4 step %.1f us (%d per control period)\n",
                sim.ea, sim.cable_damping, sim.linear_damping, sim.angular_damping, plant.omega_max() / (2 * cdpr::kPi),
                plant.step() * 1e6, plant.substeps());
    std::printf("bus: %s; LCM: %s; log: %s\n", can_interface.empty() ? "in-process loopback" : can_interface.c_str(),
                lcm.no_lcm ? "off" : (lcm.url + ", channels " + lcm.prefix + "*").c_str(), lcm.log_path.empty() ? "none" : lcm.log_path.c_str());
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // The lock-step loop; goals from the options in sequence, each with its window after arrival.
  size_t next_goal = 0;
  MoveRun* current = nullptr;
  double window_end = -1.0, done_at = -1.0;
  bool trouble = false, shutting = false;
  int drain = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (;;) {
    const double t = simulation->time();
    if (realtime) std::this_thread::sleep_until(wall0 + std::chrono::microseconds(static_cast<long long>(t * 1e6)));
    if (simulation->cycle() != Status::kOk) {
      std::fprintf(stderr, "error: the plant left the workspace at t = %.3f s\n", plant.time());
      trouble = true;
      break;
    }
    for (int k = 0; k < simulation->event_count(); ++k) {
      const cdpr::control::Event& e = simulation->event(k);
      using cdpr::control::EventCode;
      if (e.code == EventCode::kFault || e.code == EventCode::kMoveRefused || e.code == EventCode::kCommandRefused) trouble = true;
      if (e.code == EventCode::kMoveStarted && current) current->started = t;
      if (e.code == EventCode::kStopStarted && current) current->stopped = e.at;
      if (e.code == EventCode::kMoveCompleted && current) {
        current->completed = t;
        window_end = t + hold;
      }
    }
    if (current && current->completed >= 0 && t <= window_end) {
      const cdpr::Vec6<double> p = plant.pose();
      for (int j = 0; j < 6 - n; ++j) {
        const double v = p[controlled.free_at(j)];
        current->low[j] = std::fmin(current->low[j], v);
        current->high[j] = std::fmax(current->high[j], v);
      }
    }
    if (current && (current->completed < 0 || t <= window_end)) {  // the move's statistics so far
      const cdpr::host::SimulationStats& s = simulation->stats();
      current->min_tension = s.min_tension;
      for (int i = 0; i < n; ++i) current->slack_time[i] = s.slack_time[i];
      current->slack_events = s.slack_events;
    }
    // The next goal, once the last one's window is over; the end.
    const bool idle = ctl.state() == ControllerState::kHolding && !ctl.move_pending();
    if (idle && (!current || (current->completed >= 0 && t > window_end)) && next_goal < runs.size()) {
      current = runs[next_goal++].get();
      current->low = cdpr::VecF<double>::Constant(6 - n, 1e300);
      current->high = cdpr::VecF<double>::Constant(6 - n, -1e300);
      simulation->reset_stats();
      slack_seen = plant.slack_count();
      ctl.submit(current->move);
    }
    for (; current && slack_seen < plant.slack_count() && slack_seen < cdpr::host::Plant::kMaxSlackEvents; ++slack_seen)
      current->slacks.emplace_back(plant.slack_event(slack_seen).cable, plant.slack_event(slack_seen).time);
    // Goals from the options: done when the last one's window is over. Without any, a run with LCM
    // waits for commands (until --duration, a SHUTDOWN command or SIGINT).
    if (done_at < 0 && !runs.empty() && next_goal == runs.size() && current && current->completed >= 0 && t > window_end &&
        ctl.state() == ControllerState::kHolding)
      done_at = t;
    const bool finished = duration > 0 ? t >= duration : (done_at >= 0 || (runs.empty() && !commands));
    if (!shutting && (g_stop || finished || ctl.state() == ControllerState::kFault)) {
      shutting = true;
      if (ctl.state() == ControllerState::kMoving) ctl.stop_move();
    }
    if (shutting && ctl.state() != ControllerState::kMoving && ctl.state() != ControllerState::kStopping &&
        ctl.state() != ControllerState::kShutdown && drain == 0) {
      if (ctl.shutdown() != Status::kOk) break;
      drain = 1;
    }
    if (ctl.state() == ControllerState::kShutdown && ++drain > 3) break;
    if (ctl.state() == ControllerState::kBringUp && t > 5.0) {
      std::fprintf(stderr, "error: the drives did not come up within 5 s\n");
      trouble = true;
      break;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (commands) listener.stop();
  telemetry.stop();

  // The summary: the plant beside the prediction, per move.
  const double simulated = simulation->time();
  nlohmann::json out;
  out["robot"] = robot.name;
  out["plant"] = {{"ea", sim.ea}, {"cable_damping", sim.cable_damping}, {"linear_damping", sim.linear_damping},
                  {"angular_damping", sim.angular_damping}, {"omega_max", plant.omega_max()}, {"step", plant.step()},
                  {"substeps", plant.substeps()}};
  out["simulated_s"] = simulated;
  out["wall_s"] = wall;
  out["speed"] = simulated / wall;
  out["telemetry"] = {{"published", telemetry.published()}, {"dropped", telemetry.dropped()}, {"waits", telemetry.waits()}};
  nlohmann::json moves = nlohmann::json::array();
  int slack_total = 0;
  for (size_t k = 0; k < runs.size(); ++k) {
    const MoveRun& r = *runs[k];
    const cdpr::TensionPrediction& p = r.move.report().tensions;
    nlohmann::json m;
    m["law"] = r.law;
    m["forced"] = r.forced;
    if (r.forced) m["refusal"] = r.refusal;
    m["duration"] = r.move.plan().motion.duration();
    m["completed"] = r.completed >= 0 && r.stopped < 0;  // it reached its goal
    m["stopped_at"] = r.stopped >= 0 ? nlohmann::json(r.stopped) : nlohmann::json();
    nlohmann::json free = nlohmann::json::array(), predicted = nlohmann::json::array(), measured = nlohmann::json::array();
    for (int j = 0; j < 6 - n; ++j) {
      free.push_back(cdpr::coordinate_name(controlled.free_at(j)));
      predicted.push_back(p.residual_range[j]);
      measured.push_back(r.completed >= 0 && r.low.size() == 6 - n ? half_range(r.low, r.high, j) : 0.0);
    }
    m["free_coordinates"] = free;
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
    for (const auto& [cable, when] : r.slacks) sl.push_back({{"cable", robot.cables[cable].name}, {"t", when}});
    m["slack_events"] = sl;
    slack_total += r.slack_events;
    moves.push_back(m);
    {
      char how[96] = "";
      if (r.stopped >= 0)
        std::snprintf(how, sizeof how, ": stopped along its path %.3f s into it", r.stopped);
      else if (r.completed < 0)
        std::snprintf(how, sizeof how, ": not completed");
      std::printf("\nmove %zu (%s%s, %.3f s)%s\n", k + 1, r.law.c_str(), r.forced ? ", forced" : "",
                  r.move.plan().motion.duration(), how);
      if (r.forced) std::printf("  the planner refused it: %s\n", r.refusal.c_str());
      std::printf("  residual after arrival (half peak-to-peak over %.1f s): generator", hold);
      for (int j = 0; j < 6 - n; ++j) std::printf(" %s %.4f", free[j].get<std::string>().c_str(), predicted[j].get<double>());
      std::printf("; plant");
      for (int j = 0; j < 6 - n; ++j) std::printf(" %s %.4f", free[j].get<std::string>().c_str(), measured[j].get<double>());
      std::printf("\n  minimum tension: predicted (%s)", p.elastic ? "elastic cables" : "rigid cables");
      for (int i = 0; i < n; ++i) std::printf(" %.2f", tp[i].get<double>());
      if (p.elastic) {
        std::printf(" N; rigid");
        for (int i = 0; i < n; ++i) std::printf(" %.2f", tr[i].get<double>());
      }
      std::printf(" N; plant");
      for (int i = 0; i < n; ++i) std::printf(" %.2f", tm[i].get<double>());
      std::printf(" N\n  slack in the plant: ");
      if (r.slacks.empty()) std::printf("none\n");
      for (int i = 0; i < n; ++i)
        if (r.slack_time[i] > 0) std::printf("cable %s %.0f ms (first at %.3f s)  ", robot.cables[i].name, r.slack_time[i] * 1e3,
                                             [&] { for (const auto& s : r.slacks) if (s.first == i) return s.second; return 0.0; }());
      if (!r.slacks.empty()) std::printf("\n");
    }
  }
  out["moves"] = moves;
  out["slack_events"] = slack_total;
  out["status"] = trouble ? "fault" : (slack_total > 0 ? "slack" : "ok");
  std::printf("\nsimulated %.2f s in %.2f s of wall time (%.0fx real time); %llu messages published, %llu dropped\n",
                simulated, wall, simulated / wall, static_cast<unsigned long long>(telemetry.published()),
                static_cast<unsigned long long>(telemetry.dropped()));
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  // A slack cable is a result of the simulation (in the summary), not a failure of the program.
  return trouble ? 1 : 0;
}
