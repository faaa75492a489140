// Speed of the control cycle: one WinchController::process for n = 2..5 while a move streams (setpoint,
// supervision, the drive master), and the whole simulated cycle around it (loopback bus, simulated
// drives). Instruction counts: run under callgrind with
//   --toggle-collect='cdpr::control::WinchController::process*'
// and divide by the calls (tools/perf/ir-per-call.py); see README, "Speed".
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "bench_robots.hpp"
#include "controller_rig.hpp"

namespace cdpr {
namespace {

double worst(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

// Moves back and forth between two poses of each robot's workspace, planned outside the timing.
struct Shuttle {
  Vec6<double> a, b;
};
Shuttle shuttle_for(int n) {
  if (n == 2) return {test::pose(0.83, -0.54, -0.67, 0, 0, 0), test::pose(1.03, -0.54, -0.55, 0, 0, 0)};
  if (n == 3) return {test::pose(1.07, -0.85, -0.40, 0, 0, 0), test::pose(1.22, -0.70, -0.32, 0, 0, 0)};
  if (n == 4) return {test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12), test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0)};
  return {test::pose(1.1, -0.2, -0.3, 0, 0, 0), test::pose(1.1, -0.2, -0.25, 0, 0, 0)};
}

// Times only the step (or the whole cycle) with a monotonic clock (manual time): the bus, the
// drives and the planning of the next move happen between the timed sections.
void run(benchmark::State& state, bool whole_cycle) {
  const int n = static_cast<int>(state.range(0));
  test::ControllerRig rig;
  const Shuttle s = shuttle_for(n);
  rig.build(n == 2 ? "unibo-2cable" : n == 3 ? "unibo-3cable" : "unibo-4cable", s.a);
  if (!rig.run_until(control::ControllerState::kHolding, 3000)) {
    state.SkipWithError("bring-up failed");
    return;
  }
  bool towards_b = true;
  auto next_move = [&] {
    control::CheckedMove move;
    const MoveRequest r = rig.request(rig.pose_now(), towards_b ? s.b : s.a);
    towards_b = !towards_b;
    if (rig.check(r, move) != Status::kOk || rig.controller->submit(move) != Status::kOk) return false;
    rig.process();  // the move starts
    return rig.controller->state() == control::ControllerState::kMoving;
  };
  if (!next_move()) {
    state.SkipWithError("the move was refused");
    return;
  }
  for (auto _ : state) {
    if (rig.controller->state() != control::ControllerState::kMoving && !next_move()) {
      state.SkipWithError("the next move was refused");
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    if (whole_cycle) {
      rig.process();
    } else {
      rig.tx.clear();
      benchmark::DoNotOptimize(rig.controller->process(rig.now, rig.rx.frames, rig.rx.count, rig.tx));
    }
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    if (!whole_cycle) {  // the rest of the cycle, untimed: the next step sees the drives' answers
      for (int k = 0; k < rig.tx.count; ++k) rig.port->send(rig.tx.frames[k]);
      rig.drives.process(rig.now);
      rig.now += rig.config.master.sync_period_us;
      rig.rx.clear();
      rig.port->receive(rig.rx);
    }
  }
  state.counters["faults"] = rig.count(control::EventCode::kFault);
}

// One controller step while moving; rx is handed over as received (its decoding is in the step).
void BM_ControllerStepMoving(benchmark::State& state) {
  run(state, false);
}
BENCHMARK(BM_ControllerStepMoving)->DenseRange(2, 4)->UseManualTime()->ComputeStatistics("max", worst);

// The same over a fixed number of steps (two whole moves of the 4-cable shuttle: the law, the
// arrival ramp at prescribed lengths, the next move's start), so that callgrind's count per step
// compares one build with another on the same mix of phases.
void BM_ControllerStepMovingFixed(benchmark::State& state) {
  run(state, false);
}
BENCHMARK(BM_ControllerStepMovingFixed)->Arg(4)->Iterations(6000)->UseManualTime();

// The whole simulated cycle: port, controller step, loopback bus, the simulated drives.
void BM_SimulatedCycleMoving(benchmark::State& state) {
  run(state, true);
}
BENCHMARK(BM_SimulatedCycleMoving)->DenseRange(2, 4)->UseManualTime()->ComputeStatistics("max", worst);

}  // namespace
}  // namespace cdpr

BENCHMARK_MAIN();
