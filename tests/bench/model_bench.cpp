// Speed of the model on this machine: IK + Jacobians for n = 2..5, the equilibrium from lengths,
// the modal analysis at an equilibrium and both together. Run: build/tests/bench/bench_model
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "bench_robots.hpp"

namespace cdpr {
namespace {

// The worst repetition, reported beside Google Benchmark's median (machines here are shared).
double worst(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

// Times only calls that succeed.
#define CDPR_BENCH_EXPECT_OK(call, state)      \
  do {                                         \
    const Status st_ = (call);                 \
    if (st_ != Status::kOk) {                  \
      (state).SkipWithError(status_name(st_)); \
      return;                                  \
    }                                          \
  } while (0)

const Vec6<double> kNearby = test::pose(0.005, -0.005, 0.005, 0.01, -0.01, 0.01);
const Vec6<double> kPose = test::pose(1.08, -0.17, -0.10, 0.01, 0.03, 0.07);

// A pose inside each robot's static workspace (controlled coordinates; angles are a guess).
Vec6<double> start_pose(int n) {
  if (n == 2) return test::pose(0.83, -0.54, -0.67, 0, 0, 0);
  if (n == 3) return test::pose(1.07, -0.85, -0.40, 0, 0, 0);
  if (n == 5) return test::pose(1.1, -0.2, -0.3, 0, 0, 0);  // 5 cables: a small static workspace
  return kPose;
}

void BM_IkAndJacobians(benchmark::State& state) {
  const Robot robot = test::bench_robot(static_cast<int>(state.range(0)));
  PoseKinematics<double> kin;
  const Vec6<double> pose = start_pose(robot.n);
  CDPR_BENCH_EXPECT_OK(compute_pose_kinematics(robot, pose, kin), state);
  for (auto _ : state) {
    benchmark::DoNotOptimize(compute_pose_kinematics(robot, pose, kin));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_IkAndJacobians)->DenseRange(2, 5)->ComputeStatistics("max", worst);

struct AtEquilibrium {
  Robot robot;
  EquilibriumAnalysis analysis;
  PoseKinematics<double> kin;
  Status status;
  explicit AtEquilibrium(int n) : robot(test::bench_robot(n)) {
    CoordinateSplit controlled;
    default_controlled_split(n, controlled);
    status = analyse_at_controlled(robot, controlled, start_pose(n), AnalysisOptions{}, analysis);
    if (status == Status::kOk) status = compute_pose_kinematics(robot, analysis.pose, kin);
  }
  bool ready(benchmark::State& state) const {
    if (status != Status::kOk) state.SkipWithError(status_name(status));
    return status == Status::kOk;
  }
};

// From a guess 5 mm and 0.01 rad away, as a controller recomputing after a small length change
// would. (Far guesses are covered for robustness, not speed, by tests/integration.)
void BM_EquilibriumFromLengths(benchmark::State& state) {
  const AtEquilibrium at(static_cast<int>(state.range(0)));
  if (!at.ready(state)) return;
  const Vec6<double> guess = at.analysis.pose + kNearby;
  Equilibrium<double> eq;
  PoseKinematics<double> kin;
  CDPR_BENCH_EXPECT_OK(equilibrium_from_lengths(at.robot, at.analysis.lengths, guess, NewtonOptions{}, eq, kin), state);
  for (auto _ : state) {
    benchmark::DoNotOptimize(equilibrium_from_lengths(at.robot, at.analysis.lengths, guess, NewtonOptions{}, eq, kin));
  }
  state.counters["iterations"] = eq.report.iterations;
}
BENCHMARK(BM_EquilibriumFromLengths)->DenseRange(2, 5)->ComputeStatistics("max", worst);

void BM_FrequenciesAtEquilibrium(benchmark::State& state) {
  const AtEquilibrium at(static_cast<int>(state.range(0)));
  if (!at.ready(state)) return;
  EquilibriumAnalysis out;
  CDPR_BENCH_EXPECT_OK(analyse_free_motion(at.robot, at.kin, at.analysis.tensions, AnalysisOptions{}, out), state);
  for (auto _ : state) {
    benchmark::DoNotOptimize(analyse_free_motion(at.robot, at.kin, at.analysis.tensions, AnalysisOptions{}, out));
  }
}
BENCHMARK(BM_FrequenciesAtEquilibrium)->DenseRange(2, 5)->ComputeStatistics("max", worst);

void BM_EquilibriumAndFrequencies(benchmark::State& state) {
  const AtEquilibrium at(static_cast<int>(state.range(0)));
  if (!at.ready(state)) return;
  const Vec6<double> guess = at.analysis.pose + kNearby;
  EquilibriumAnalysis out;
  CDPR_BENCH_EXPECT_OK(analyse_at_lengths(at.robot, at.analysis.lengths, guess, AnalysisOptions{}, out), state);
  for (auto _ : state) {
    benchmark::DoNotOptimize(analyse_at_lengths(at.robot, at.analysis.lengths, guess, AnalysisOptions{}, out));
  }
}
BENCHMARK(BM_EquilibriumAndFrequencies)->DenseRange(2, 5)->ComputeStatistics("max", worst);

}  // namespace
}  // namespace cdpr

BENCHMARK_MAIN();
