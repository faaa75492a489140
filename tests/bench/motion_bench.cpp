// Speed of the motion module: one SetpointGenerator::update (one RK4 step of the internal dynamics
// and the IK) for n = 2..5, the band-shaper design, one shaped-law sample.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "cdpr/control/move_check.hpp"
#include "cdpr/motion/band_shaper.hpp"
#include "cdpr/motion/planner.hpp"
#include "bench_robots.hpp"

namespace cdpr {
namespace {

double worst(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

// A short move inside each robot's static workspace.
void move_for(int n, Vec6<double>& from, Vec6<double>& to) {
  if (n == 2) {
    from = test::pose(0.83, -0.54, -0.67, 0, 0, 0);
    to = test::pose(0.93, -0.54, -0.62, 0, 0, 0);
  }
  if (n == 3) {
    from = test::pose(1.07, -0.85, -0.40, 0, 0, 0);
    to = test::pose(1.17, -0.75, -0.40, 0, 0, 0);
  }
  if (n == 4) {
    from = test::pose(0.36, -0.82, -0.37, 0, 0, 0.12);
    to = test::pose(1.82, 0.55, -0.37, 0, 0, 0);
  }
  if (n == 5) {
    from = test::pose(1.1, -0.2, -0.3, 0, 0, 0);
    to = test::pose(1.1, -0.2, -0.25, 0, 0, 0);
  }
}

void BM_SetpointUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Robot robot = test::bench_robot(n);
  MoveRequest r;
  move_for(n, r.from, r.to);
  default_controlled_split(n, r.controlled);
  r.T = 2.0;
  r.hold_time = 0.0;
  r.min_tension = -1e9;
  Plan plan;
  PlanReport report;
  Status st = plan_move(robot, r, plan, report);
  auto gen = std::make_unique<SetpointGenerator>();
  if (st == Status::kOk) st = gen->check_and_arm(robot, plan);
  if (st != Status::kOk) {
    state.SkipWithError(status_name(st));
    return;
  }
  Setpoint s;
  int k = 0;
  const int cycles = static_cast<int>(plan.motion.duration() * 1000) - 1;
  for (auto _ : state) {
    if (++k > cycles) {  // restart the move outside the timing
      state.PauseTiming();
      gen->check_and_arm(robot, plan);
      k = 1;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(gen->process(k * 1e-3, s));
  }
}
BENCHMARK(BM_SetpointUpdate)->DenseRange(2, 5)->ComputeStatistics("max", worst);

// The band shaper's design, as a controller would redesign it when a goal arrives: Section VI's
// band (ratio 1.9, ζ 0.02), the user's 3-cable band (2.8), a ratio-3 band at 2 %, 1-4 Hz (4) and
// 0.5-5 Hz (10), at 5 % unless said, and 0.5-5 Hz at 2 % (the costliest tolerance the tests try).
// Targets: ≤ 1 ms for ratios ≤ 3, ≤ 10 ms for ratio 10.
void BM_BandShaperDesign(benchmark::State& state) {
  static constexpr double kBands[][4] = {{1.19, 2.21, 0.02, 0.05}, {0.69, 1.94, 0.0, 0.05}, {1.0, 3.0, 0.0, 0.02},
                                         {1.0, 4.0, 0.0, 0.05},    {0.5, 5.0, 0.0, 0.05},   {0.5, 5.0, 0.0, 0.02}};
  const double* b = kBands[state.range(0)];
  state.SetLabel(std::to_string(b[0]).substr(0, 4) + "-" + std::to_string(b[1]).substr(0, 4) + " Hz");
  InputShaper s;
  for (auto _ : state) benchmark::DoNotOptimize(band_shaper(b[0], b[1], b[2], b[3], s));
}
BENCHMARK(BM_BandShaperDesign)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond)->ComputeStatistics("max", worst);

// Section VI's shaped law (eq. 70's shaper), sampled every millisecond over its duration, repeatedly.
void sample_along(benchmark::State& state, double jerk_time) {
  ShapedLaw law{{1.5, 0.2}, {}};
  multi_mode_shaper(1.19, 2.21, law.shaper);
  law.jerk_time = jerk_time;
  const double end = law.duration();
  double t = 0.0;
  for (auto _ : state) {
    t = t > end ? 0.0 : t + 1e-3;
    benchmark::DoNotOptimize(sample_shaped(law, t));
  }
}

void BM_ShapedLawSample(benchmark::State& state) {
  sample_along(state, 0.0);
}
BENCHMARK(BM_ShapedLawSample)->ComputeStatistics("max", worst);

// The same with a jerk-limited base law (two law samples and two integrals per impulse).
void BM_JerkLimitedLawSample(benchmark::State& state) {
  sample_along(state, 0.1);
}
BENCHMARK(BM_JerkLimitedLawSample)->ComputeStatistics("max", worst);

// Section VI's move (the paper's prototype, 4 cables), with elastic cables (EA 1e5 N) or rigid ones.
MoveRequest section6_request(bool elastic) {
  MoveRequest r;
  r.from = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
  r.to = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0);
  default_controlled_split(4, r.controlled);
  r.frequency_angle_law = AngleLaw::kHoldMean;
  if (elastic) r.elasticity = CableElasticity{1e5, 0.05};
  return r;
}

// The dry run of Section VI's shaped move (2.39 s and a 2 s hold at 1 kHz) with rigid cables
// (arg 0) and with the elastic tension filter (arg 1, EA 1e5 N): what a move's acceptance costs.
void BM_DryRun(benchmark::State& state) {
  const Robot robot = test::bench_robot(4);
  const MoveRequest r = section6_request(state.range(0) == 1);
  Plan plan;
  PlanReport report;
  if (plan_move(robot, r, plan, report) != Status::kOk) {
    state.SkipWithError("planning failed");
    return;
  }
  auto gen = std::make_unique<SetpointGenerator>();
  for (auto _ : state) benchmark::DoNotOptimize(gen->check_and_arm(robot, plan));
}
BENCHMARK(BM_DryRun)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A goal's latency to its first setpoint, as the programs take one (host/app/run_setup.cpp): Section
// VI's move planned (frequencies, band shaper, law), checked (the dry run and the winch limits over
// every setpoint), armed and its first setpoint computed. Rigid (arg 0) and elastic cables (arg 1).
void BM_GoalToFirstSetpoint(benchmark::State& state) {
  const Robot robot = test::bench_robot(4);
  const MoveRequest r = section6_request(state.range(0) == 1);
  control::SetpointLimits limits;  // the prototype's winches are not the limit of this move
  limits.n = 4;
  limits.period = r.control_period;
  for (int i = 0; i < 4; ++i) limits.cable[i] = bus::WinchLimits{2.0, 20.0};
  auto plan = std::make_unique<Plan>();
  auto gen = std::make_unique<SetpointGenerator>();
  auto move = std::make_unique<control::CheckedMove>();
  for (auto _ : state) {
    PlanReport report;
    Setpoint first;
    Status st = plan_move(robot, r, *plan, report);
    if (st == Status::kOk) st = control::check_move(robot, limits, *plan, *move);
    if (st == Status::kOk) st = gen->arm(robot, move->plan());
    if (st == Status::kOk) st = gen->process(0.0, first);
    if (st != Status::kOk) {
      state.SkipWithError(status_message(st));
      return;
    }
    benchmark::DoNotOptimize(first);
  }
}
BENCHMARK(BM_GoalToFirstSetpoint)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cdpr

BENCHMARK_MAIN();
