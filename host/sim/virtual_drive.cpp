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

int VirtualDrive::Pdo::bytes() const {
  int bits = 0;
  for (int k = 0; k < count; ++k) bits += static_cast<int>(words[k] & 0xFF);
  return bits / 8;
}

VirtualDrive::Pdo VirtualDrive::pdo(bool transmit, int k) const {
  const std::uint16_t comm = static_cast<std::uint16_t>((transmit ? 0x1800 : 0x1400) + k);
  const std::uint16_t map = static_cast<std::uint16_t>((transmit ? 0x1A00 : 0x1600) + k);
  const std::uint8_t node = config_.node;
  Pdo p;
  // Factory defaults (CiA 402 drive profile): RPDO1 target, RPDO2 controlword, TPDO1 status + position.
  if (transmit) {
    p.cob = k == 0 ? kTpdo1Base + node : (0x80000000u | (kTpdo2Base + node));
    p.type = k == 0 ? 1 : 255;
    if (k == 0) { p.count = 2; p.words[0] = 0x60410010u; p.words[1] = 0x60640020u; }
    else { p.count = 1; p.words[0] = 0x60410010u; }
  } else {
    p.cob = (k == 0 ? kRpdo1Base : kRpdo2Base) + node;
    p.type = k == 0 ? 1 : 255;
    p.count = 1;
    p.words[0] = k == 0 ? 0x607A0020u : 0x60400010u;
  }
  if (has(comm, 1)) p.cob = od(comm, 1);
  if (has(comm, 2)) p.type = od(comm, 2);
  if (has(map, 0)) {
    p.count = static_cast<int>(std::min<std::uint32_t>(od(map, 0), 8));
    for (int j = 0; j < p.count; ++j) p.words[j] = od(map, static_cast<std::uint8_t>(j + 1));
  }
  p.enabled = (p.cob & 0x80000000u) == 0;
  p.cob &= 0x7FF;
  return p;
}

void VirtualDrive::send_tpdo(const Pdo& p, std::vector<CanFrame>& tx) {
  std::uint8_t b[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int at = 0;
  for (int j = 0; j < p.count && at < 8; ++j) {
    const std::uint16_t index = static_cast<std::uint16_t>(p.words[j] >> 16);
    const int n = static_cast<int>(p.words[j] & 0xFF) / 8;
    std::uint32_t v = 0;
    if (index == object::kStatusword) {
      v = statusword_of(state_);
      last_sent_statusword_ = static_cast<std::uint16_t>(v);  // only a PDO that carries it counts
    }
    if (index == object::kPositionActual) v = static_cast<std::uint32_t>(position());
    for (int i = 0; i < n && at + i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
    at += n;
  }
  tx.push_back(make_frame(p.cob, b, at));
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
        resp.value = req.index == object::kStatusword       ? statusword_of(state_)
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
      for (int k = 0; k < 2; ++k) {
        const Pdo p = pdo(true, k);
        if (p.enabled && p.type >= 1 && p.type <= 240) send_tpdo(p, tx);
      }
    }
    return;
  }
  for (int k = 0; k < 2; ++k) {
    const Pdo p = pdo(false, k);
    if (!p.enabled || f.id() != p.cob || f.len != p.bytes()) continue;
    int at = 0;
    for (int j = 0; j < p.count; ++j) {
      const std::uint16_t index = static_cast<std::uint16_t>(p.words[j] >> 16);
      const int n = static_cast<int>(p.words[j] & 0xFF) / 8;
      std::uint32_t v = 0;
      for (int i = 0; i < n; ++i) v |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
      at += n;
      if (index == object::kTargetPosition) pending_target_ = static_cast<std::int32_t>(v);
      if (index == object::kControlword) {
        controlword_ = static_cast<std::uint16_t>(v);
        if ((controlword_ & 0x06) == 0x02) ++quick_stops_;
        const DriveState next = apply_controlword(state_, controlword_);
        if (!refuse_ || next == DriveState::kQuickStopActive || next == DriveState::kSwitchOnDisabled) state_ = next;
      }
      // Any other index (the dummy 0x0007 included) is skipped.
    }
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
  // Event-driven TPDOs (type 254/255): on entering operational and whenever the statusword changes.
  const bool operational = nmt_ == NmtState::kOperational;
  if (operational && !tpdo_silent_) {
    for (int k = 0; k < 2; ++k) {
      const Pdo p = pdo(true, k);
      if (p.enabled && p.type >= 254 && (!was_operational_ || statusword_of(state_) != last_sent_statusword_))
        send_tpdo(p, tx);
    }
  }
  was_operational_ = operational;
  const std::uint32_t period_ms = od(object::kHeartbeatProducer, 0);
  if (period_ms > 0 && !heartbeat_stopped_ && now >= next_heartbeat_us_ && nmt_ != NmtState::kBootUp) {
    next_heartbeat_us_ = now + period_ms * 1000ull;
    tx.push_back(heartbeat_frame(config_.node, nmt_));
  }
}

}  // namespace cdpr::host
