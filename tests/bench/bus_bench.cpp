// DriveMaster::process per cycle in operation (targets out, TPDOs in) for 4 and 8 drives.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "bus_rig.hpp"

namespace cdpr {
namespace {

double worst(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

void BM_DriveMasterProcess(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  test::BusRig rig;
  rig.build(n);
  for (int k = 0; k < 3000 && rig.master.state() != bus::MasterState::kOperational; ++k) rig.process();
  if (rig.master.state() != bus::MasterState::kOperational) {
    state.SkipWithError("bring-up failed");
    return;
  }
  // One cycle's worth of received frames: a TPDO from every drive, and (every 20th cycle, as at
  // 50 ms heartbeats and 1 kHz) a heartbeat too.
  std::vector<bus::CanFrame> rx;
  for (int i = 0; i < n; ++i) {
    std::uint8_t b[6] = {0x27, 0x00, 0x10, 0x27, 0x00, 0x00};
    b[2] = static_cast<std::uint8_t>(rig.master.drive(i).actual_counts);
    bus::put_u32(b + 2, static_cast<std::uint32_t>(rig.master.drive(i).actual_counts));
    rx.push_back(bus::make_frame(bus::kTpdo1Base + static_cast<std::uint32_t>(i + 1), b, 6));
  }
  for (int i = 0; i < n; ++i)
    rx.push_back(bus::heartbeat_frame(static_cast<std::uint8_t>(i + 1), bus::NmtState::kOperational));
  long k = 0;
  bus::FrameBuffer tx;
  std::uint64_t now = rig.now;
  for (auto _ : state) {
    now += rig.config.sync_period_us;
    tx.clear();
    benchmark::DoNotOptimize(rig.master.process(now, rx.data(), (++k % 20 == 0) ? 2 * n : n, tx));
  }
  if (rig.master.state() != bus::MasterState::kOperational) state.SkipWithError("left operation while timing");
  state.counters["frames_out"] = tx.count;
}
BENCHMARK(BM_DriveMasterProcess)->Arg(4)->Arg(8)->ComputeStatistics("max", worst);

}  // namespace
}  // namespace cdpr

BENCHMARK_MAIN();
