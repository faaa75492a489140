#include "cdpr/bus/sdo_configurator.hpp"

namespace cdpr::bus {

void SdoConfigurator::clear(std::uint8_t node) {
  node_ = node;
  count_ = next_ = 0;
  waiting_ = false;
}

bool SdoConfigurator::add(std::uint16_t index, std::uint8_t subindex, std::uint32_t value, std::uint8_t size) {
  if (count_ >= kMaxConfigSdos) return false;
  writes_[count_++] = SdoWrite{index, subindex, value, size, false};
  return true;
}

bool SdoConfigurator::add_read(std::uint16_t index, std::uint8_t subindex) {
  if (count_ >= kMaxConfigSdos) return false;
  writes_[count_++] = SdoWrite{index, subindex, 0, 4, true};
  return true;
}

std::uint32_t SdoConfigurator::read_value(std::uint16_t index, std::uint8_t subindex) const {
  for (int k = 0; k < count_ && k < next_; ++k)
    if (writes_[k].read && writes_[k].index == index && writes_[k].subindex == subindex) return writes_[k].value;
  return 0;
}

SdoConfigurator::Progress SdoConfigurator::process(std::uint64_t now, std::uint32_t timeout_us, int drive,
                                                   MasterContext& master) {
  if (done()) return Progress::kDone;
  if (waiting_) {
    if (now - sent_us_ <= timeout_us) return Progress::kBusy;
    master.raise(FaultCause::kSdoTimeout, drive, writes_[next_].index);
    return Progress::kTimedOut;
  }
  const SdoWrite& w = writes_[next_];
  SdoRequest r;
  r.write = !w.read;
  r.index = w.index;
  r.subindex = w.subindex;
  r.value = w.read ? 0 : w.value;
  r.size = w.size;
  master.send(sdo_request_frame(node_, r));
  waiting_ = true;
  sent_us_ = now;
  return Progress::kBusy;
}

bool SdoConfigurator::on_response(const SdoResponse& r, int drive, MasterContext& master) {
  if (!waiting_) return false;
  SdoWrite& want = writes_[next_];
  if (r.index != want.index || r.subindex != want.subindex) return false;
  if (want.read) want.value = r.abort ? 0 : r.value;  // a drive without the object: unknown, not a fault
  if (r.abort && !want.read) {
    master.raise(FaultCause::kSdoAbort, drive, r.value);
    return true;
  }
  waiting_ = false;
  ++next_;
  return true;
}

}  // namespace cdpr::bus
