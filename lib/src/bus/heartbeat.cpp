#include "cdpr/bus/heartbeat.hpp"

namespace cdpr::bus {

void HeartbeatProducer::process(std::uint64_t now, NmtState state, MasterContext& master) {
  if (now < next_us_) return;
  master.send(heartbeat_frame(node_, state));
  next_us_ += period_us_;
  if (next_us_ <= now) next_us_ = now + period_us_;
}

void HeartbeatConsumer::process(std::uint64_t now, std::uint32_t timeout_us, int drive, MasterContext& master) const {
  if (now - last_us_ > timeout_us)
    master.raise(FaultCause::kHeartbeatTimeout, drive, static_cast<std::uint32_t>(now - last_us_));
}

void SyncProducer::send(MasterContext& master) {
  master.send(sync_frame());
  ++master.counters().syncs;
}

}  // namespace cdpr::bus
