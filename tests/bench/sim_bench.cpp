// Speed of the host simulation and of the telemetry's share of the control thread.
//  - BM_SimulationCycle/EA: one lock-step cycle (controller, loopback bus, simulated drives, the
//    plant's RK4 substeps) while Section VI's shaped move shuttles, for three cable stiffnesses
//    (the substeps grow with sqrt(EA)); 1 ms divided by the time is the speed over real time.
//  - BM_TelemetryPush: what the control thread pays to report one cycle (after_process: SETPOINT,
//    DRIVES, BUS; push_plant; every cycle, the worst case), the publisher thread running on memq.
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "cdpr/control/move_check.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/telemetry.hpp"
#include "cdpr/host/sim/simulation.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct SimRig {
  Robot robot = test::load_robot("unibo-4cable");
  host::Simulation sim;
  host::MoveDefaults defaults;
  Vec6<double> a = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12), b = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0);
  bool towards_b = true;
  Vec6<double> at;

  bool build(double ea) {
    host::SimulationConfig sc;
    sc.controller = control::make_controller_config(robot, 1000.0, bus::WinchLimits{2.0, 10.0});
    sc.plant.ea = ea;
    EquilibriumAnalysis start;
    if (analyse_at_controlled(robot, test::controlled(robot.n), a, AnalysisOptions{}, start) != Status::kOk)
      return false;
    if (sim.init(robot, sc, start.pose, start.lengths)) return false;
    at = start.pose;
    for (int k = 0; k < 3000 && sim.controller().state() != control::ControllerState::kHolding; ++k) sim.process();
    return sim.controller().state() == control::ControllerState::kHolding;
  }
  // The next move of the shuttle, planned and submitted (outside any timing).
  bool next_move() {
    control::CheckedMove move;
    Plan plan;
    PlanReport report;
    const MoveRequest r = defaults.request(at, towards_b ? b : a, test::controlled(robot.n));
    if (plan_move(robot, r, plan, report) != Status::kOk) return false;
    if (control::check_move(robot, sim.controller().limits(), plan, move) != Status::kOk) return false;
    // The next start: the equilibrium at the lengths this move leaves the winches at.
    EquilibriumAnalysis next;
    if (analyse_at_lengths(robot, move.report().tensions.held_lengths, plan.goal, AnalysisOptions{}, next) !=
        Status::kOk)
      return false;
    at = next.pose;
    towards_b = !towards_b;
    if (sim.controller().submit(move) != Status::kOk) return false;
    sim.process();  // the move starts, or is refused (then the shuttle is broken)
    return sim.controller().state() == control::ControllerState::kMoving;
  }
};

void BM_SimulationCycle(benchmark::State& state) {
  SimRig rig;
  if (!rig.build(static_cast<double>(state.range(0)))) {
    state.SkipWithError("set-up failed");
    return;
  }
  for (auto _ : state) {
    if (rig.sim.controller().state() == control::ControllerState::kHolding && !rig.next_move()) {
      state.SkipWithError("a move was refused");
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(rig.sim.process());
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["substeps"] = rig.sim.plant().substeps();
}
BENCHMARK(BM_SimulationCycle)->Arg(100000)->Arg(1500000)->Arg(10000000)->UseManualTime();

void BM_TelemetryPush(benchmark::State& state) {
  SimRig rig;
  if (!rig.build(1e5) || !rig.next_move()) {
    state.SkipWithError("set-up failed");
    return;
  }
  host::Telemetry telemetry;
  host::TelemetryConfig tc;
  tc.url = "memq://";
  tc.telemetry_rate_hz = 1000.0;  // every cycle
  if (const host::Error e = telemetry.start(tc, rig.robot)) {
    state.SkipWithError(e.message.c_str());
    return;
  }
  cdpr::plant_t plant{};
  plant.n = 4;
  std::uint64_t cycle = 0, now = 1000;
  for (auto _ : state) {
    if (rig.sim.controller().state() == control::ControllerState::kHolding && !rig.next_move()) {
      state.SkipWithError("a move was refused");
      break;
    }
    rig.sim.process();  // untimed: the controller moves on
    const auto t0 = std::chrono::steady_clock::now();
    plant.utime = static_cast<std::int64_t>(now);
    telemetry.push_plant(plant);
    telemetry.after_process(now, rig.sim.controller(), cycle++);
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    now += 1000;
  }
  telemetry.stop();
  state.counters["dropped"] = static_cast<double>(telemetry.dropped());
}
BENCHMARK(BM_TelemetryPush)->UseManualTime();

}  // namespace
}  // namespace cdpr

BENCHMARK_MAIN();
