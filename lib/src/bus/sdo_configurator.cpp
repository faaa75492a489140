#include "cdpr/bus/sdo_configurator.hpp"

namespace cdpr::bus {

void SdoConfigurator::clear(std::uint8_t node) {
  node_ = node;
  count_ = next_ = 0;
  waiting_ = false;
}

bool SdoConfigurator::add(std::uint16_t index, std::uint8_t subindex, std::uint32_t value, std::uint8_t size) {
  if (count_ >= kMaxConfigSdos) return false;
  writes_[count_++] = SdoWrite{index, subindex, value, size};
  return true;
}

SdoConfigurator::Step SdoConfigurator::process(std::uint64_t now, std::uint32_t timeout_us, int drive,
                                               MasterContext& master) {
  if (done()) return Step::kDone;
  if (waiting_) {
    if (now - sent_us_ <= timeout_us) return Step::kBusy;
    master.raise(FaultCause::kSdoTimeout, drive, writes_[next_].index);
    return Step::kTimedOut;
  }
  const SdoWrite& w = writes_[next_];
  SdoRequest r;
  r.write = true;
  r.index = w.index;
  r.subindex = w.subindex;
  r.value = w.value;
  r.size = w.size;
  master.send(sdo_request_frame(node_, r));
  waiting_ = true;
  sent_us_ = now;
  return Step::kBusy;
}

bool SdoConfigurator::on_response(const SdoResponse& r, int drive, MasterContext& master) {
  if (!waiting_) return false;
  const SdoWrite& want = writes_[next_];
  if (r.index != want.index || r.subindex != want.subindex) return false;
  if (r.abort) {
    master.raise(FaultCause::kSdoAbort, drive, r.value);
    return true;
  }
  waiting_ = false;
  ++next_;
  return true;
}

}  // namespace cdpr::bus
