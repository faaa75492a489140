#include "sim/virtual_drive.hpp"

#include <algorithm>
#include <cmath>

namespace cdpr::host {

using namespace cdpr::bus;

namespace {
std::uint32_t key(std::uint16_t index, std::uint8_t sub) { return (static_cast<std::uint32_t>(index) << 8) | sub; }
bool known_object(std::uint16_t index) {
  return index == object::kModesOfOperation || index == object::kInterpolationPeriod ||
         index == object::kHeartbeatProducer || index == object::kFollowingErrorWindow ||
         index == object::kControlword || index == object::kTargetPosition || index == object::kStatusword ||
         index == object::kPositionActual || (index >= 0x1400 && index <= 0x1403) || (index >= 0x1600 && index <= 0x1603) ||
         (index >= 0x1800 && index <= 0x1803) || (index >= 0x1A00 && index <= 0x1A03);
}
}  // namespace

VirtualDrive::VirtualDrive(const VirtualDriveConfig& config) : config_(config) {
  position_ = config.initial_counts;
  target_ = pending_target_ = config.initial_counts;
}

std::uint32_t VirtualDrive::od(std::uint16_t index, std::uint8_t sub) const {
  auto it = od_.find(key(index, sub));
  return it == od_.end() ? 0 : it->second;
}

void VirtualDrive::handle(const CanFrame& f, std::vector<CanFrame>& tx) {
  const std::uint8_t node = config_.node;
  NmtCommand cmd;
  std::uint8_t target_node = 0;
  SdoRequest req;
  if (decode_nmt(f, cmd, target_node)) {
    if (target_node != 0 && target_node != node) return;
    if (cmd == NmtCommand::kResetCommunication || cmd == NmtCommand::kResetNode) {
      nmt_ = NmtState::kPreOperational;
      boot_pending_ = true;
    } else if (cmd == NmtCommand::kStart) {
      nmt_ = NmtState::kOperational;
    } else if (cmd == NmtCommand::kStop) {
      nmt_ = NmtState::kStopped;
    } else if (cmd == NmtCommand::kPreOperational) {
      nmt_ = NmtState::kPreOperational;
    }
    return;
  }
  if (f.id() == kSdoRxBase + node && f.len == 8) {
    std::uint8_t n = 0;
    SdoResponse resp;
    if (!decode_sdo_request(f, n, req)) {
      resp.abort = true;
      resp.index = get_u16(f.data + 1);
      resp.subindex = f.data[3];
      resp.value = kSdoAbortUnknownCommand;
    } else {
      resp.index = req.index;
      resp.subindex = req.subindex;
      if (!known_object(req.index)) {
        resp.abort = true;
        resp.value = kSdoAbortNoObject;
      } else if (req.write) {
        if (req.index == object::kModesOfOperation && req.value != 8) {
          resp.abort = true;
          resp.value = kSdoAbortValueRange;
        } else {
          od_[key(req.index, req.subindex)] = req.value;
          resp.write = true;
        }
      } else {
        resp.write = false;
        resp.size = 4;
        resp.value = req.index == object::kStatusword     ? statusword_of(state_)
                     : req.index == object::kPositionActual ? static_cast<std::uint32_t>(position())
                                                            : od(req.index, req.subindex);
      }
    }
    tx.push_back(sdo_response_frame(node, resp));
    return;
  }
  if (nmt_ != NmtState::kOperational) return;
  if (f.id() == kSyncId) {
    target_ = pending_target_;
    if (!tpdo_silent_) {
      std::uint8_t b[6];
      put_u16(b, statusword_of(state_));
      put_u32(b + 2, static_cast<std::uint32_t>(position()));
      tx.push_back(make_frame(kTpdo1Base + node, b, 6));
    }
    return;
  }
  if (f.id() == kRpdo1Base + node && f.len == 4) {
    pending_target_ = static_cast<std::int32_t>(get_u32(f.data));
    return;
  }
  if (f.id() == kRpdo2Base + node && f.len == 2) {
    controlword_ = get_u16(f.data);
    if ((controlword_ & 0x06) == 0x02) ++quick_stops_;
    const DriveState next = apply_controlword(state_, controlword_);
    if (!refuse_ || next == DriveState::kQuickStopActive || next == DriveState::kSwitchOnDisabled) state_ = next;
  }
}

void VirtualDrive::process(std::uint64_t now, const std::vector<CanFrame>& rx, std::vector<CanFrame>& tx) {
  const double dt = last_us_ == 0 ? 0.0 : (now - last_us_) * 1e-6;
  last_us_ = now;
  if (reboot_pending_) {
    reboot_pending_ = false;
    state_ = DriveState::kSwitchOnDisabled;
    nmt_ = NmtState::kPreOperational;
    boot_pending_ = true;
  }
  for (const CanFrame& f : rx) handle(f, tx);
  if (boot_pending_) {
    boot_pending_ = false;
    tx.push_back(heartbeat_frame(config_.node, NmtState::kBootUp));
    next_heartbeat_us_ = now;
  }
  if (pending_emcy_ >= 0) {
    Emergency e;
    e.error_code = static_cast<std::uint16_t>(pending_emcy_);
    e.error_register = 0x01;
    tx.push_back(emcy_frame(config_.node, e));
    state_ = DriveState::kFault;
    pending_emcy_ = -1;
  }
  // CSP following: first order towards the target, rate limited, only when enabled.
  if (state_ == DriveState::kOperationEnabled && !frozen_ && dt > 0.0) {
    const double error = target_ - position_;
    double step = error * std::min(1.0, dt / config_.time_constant_s);
    const double limit = config_.max_counts_per_s * dt;
    step = std::max(-limit, std::min(limit, step));
    position_ += step;
    if (std::fabs(target_ - position_) < 0.5) position_ = target_;
  }
  const std::uint32_t period_ms = od(object::kHeartbeatProducer, 0);
  if (period_ms > 0 && !heartbeat_stopped_ && now >= next_heartbeat_us_ && nmt_ != NmtState::kBootUp) {
    next_heartbeat_us_ = now + period_ms * 1000ull;
    tx.push_back(heartbeat_frame(config_.node, nmt_));
  }
}

}  // namespace cdpr::host
