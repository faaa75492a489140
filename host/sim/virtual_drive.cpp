#include "cdpr/host/sim/virtual_drive.hpp"

#include "cdpr/capacity.hpp"
#include "cdpr/host/sim/virtual_drive_objects.hpp"

#include <algorithm>
#include <cmath>

namespace cdpr::host {

using namespace cdpr::bus;

namespace {
constexpr std::uint16_t kHeartbeatConsumer = 0x1016;
constexpr std::uint16_t kAbortConnectionOption = 0x6007;
constexpr std::uint16_t kSyncCobId = 0x1005;
constexpr std::uint16_t kModesDisplay = 0x6061;
constexpr std::uint16_t kQuickStopOption = 0x605A;
constexpr std::uint16_t kFaultReactionOption = 0x605E;
constexpr std::uint16_t kQuickStopDeceleration = 0x6085;
// CiA 301 SDO abort codes the drive's server gives beyond lib's.
constexpr std::uint32_t kAbortReadOnly = 0x06010002u;
constexpr std::uint32_t kAbortNoSubindex = 0x06090011u;
constexpr std::uint32_t kAbortLength = 0x06070010u;
constexpr std::uint32_t kAbortNotMappable = 0x06040041u;
constexpr std::uint32_t kAbortPdoLength = 0x06040042u;

std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
  return (static_cast<std::uint32_t>(index) << 8) | sub;
}
bool pdo_parameter(std::uint16_t index) {
  return index >= 0x1400 && index <= 0x1A03;
}
bool pdo_mapping_object(std::uint16_t index) {
  return (index >= 0x1600 && index < 0x1600 + kVirtualDrivePdos) ||
         (index >= 0x1A00 && index < 0x1A00 + kVirtualDrivePdos);
}

PdoMapping mapping_from_words(const std::uint32_t* words, int count) {
  PdoMapping m;
  m.count = count;
  for (int j = 0; j < count; ++j) {
    m.entries[j].index = static_cast<std::uint16_t>(words[j] >> 16);
    m.entries[j].subindex = static_cast<std::uint8_t>(words[j] >> 8);
    m.entries[j].bits = static_cast<std::uint8_t>(words[j]);
  }
  return m;
}
}  // namespace

VirtualDrive::VirtualDrive(const VirtualDriveConfig& config) : config_(config), noise_(0xCD0u + config.node) {
  position_ = config.initial_counts;
  target_ = pending_target_ = config.initial_counts;
  from_ = config.initial_counts;
  refresh_pdos();
  refresh_cached_objects();
}

void VirtualDrive::refresh_filter() {
  for (std::uint32_t& w : filter_) w = 0;
  auto accept = [this](std::uint32_t id) {
    if (id < 2048) filter_[id / 32] |= 1u << (id % 32);
  };
  accept(kNmtId);
  accept(cached_.sync_cob);
  accept(kSdoRxBase + config_.node);
  for (std::uint32_t id = kHeartbeatBase + 1; id <= kHeartbeatBase + 127; ++id) accept(id);
  for (const Pdo& p : rpdo_)
    if (p.enabled) accept(p.cob);
}

void VirtualDrive::refresh_cached_objects() {
  cached_.sync_cob = od(kSyncCobId, 0) & 0x7FF;
  cached_.heartbeat_consumer = od(kHeartbeatConsumer, 1);
  cached_.heartbeat_producer_ms = od(object::kHeartbeatProducer, 0);
  // 0x60C2: value × 10^index s, set by the master to the SYNC period.
  const std::uint32_t value = od(object::kInterpolationPeriod, 1);
  const std::int8_t index = static_cast<std::int8_t>(od(object::kInterpolationPeriod, 2));
  double seconds = value;
  for (int k = 0; k < (index < 0 ? -index : index); ++k) seconds = index < 0 ? seconds / 10.0 : seconds * 10.0;
  cached_.interpolation_us = value > 0 ? static_cast<std::uint64_t>(std::llround(seconds * 1e6)) : 0;
  refresh_filter();
}

double VirtualDrive::command_counts(std::uint64_t now) const {
  if (period_us_ == 0) return target_;
  // A SYNC late: the last segment's speed carries on (the drive extrapolates missing setpoints)
  // until the SYNC loss is a fault (process()); a drive at rest simply holds.
  if (now >= sync_us_ + period_us_)
    return target_ + segment_speed_ * static_cast<double>(now - sync_us_ - period_us_) * 1e-6;
  const double s = static_cast<double>(now - sync_us_) / static_cast<double>(period_us_);
  return from_ + (target_ - from_) * s;
}

std::uint32_t VirtualDrive::od(std::uint16_t index, std::uint8_t sub) const {
  const std::uint32_t k = key(index, sub);
  for (int i = 0; i < od_count_; ++i)
    if (od_[i].key == k) return od_[i].value;
  const OdSubEntry* e = virtual_drive_entry(index, sub);
  if (e == nullptr) return 0;
  return e->node_relative ? e->default_value + config_.node : e->default_value;
}

bool VirtualDrive::write_od(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  const std::uint32_t k = key(index, sub);
  for (int i = 0; i < od_count_; ++i) {
    if (od_[i].key == k) {
      od_[i].value = value;
      refresh_cached_objects();
      return true;
    }
  }
  if (od_count_ == kObjects) return false;
  od_[od_count_++] = Entry{k, value};
  refresh_cached_objects();
  return true;
}

VirtualDrive::Pdo VirtualDrive::pdo_from_od(bool transmit, int k) const {
  const std::uint16_t comm = static_cast<std::uint16_t>((transmit ? 0x1800 : 0x1400) + k);
  const std::uint16_t map = static_cast<std::uint16_t>((transmit ? 0x1A00 : 0x1600) + k);
  // What was written, or the factory defaults of the object table (virtual_drive_objects.cpp).
  std::uint32_t words[8] = {};
  Pdo p;
  p.cob = od(comm, 1);
  p.type = od(comm, 2);
  const int count = static_cast<int>(std::min<std::uint32_t>(od(map, 0), 8));
  for (int j = 0; j < count; ++j) words[j] = od(map, static_cast<std::uint8_t>(j + 1));
  p.mapping = mapping_from_words(words, count);
  p.enabled = (p.cob & 0x80000000u) == 0;
  p.cob &= 0x7FF;
  return p;
}

void VirtualDrive::refresh_pdos() {
  for (int k = 0; k < 2; ++k) {
    rpdo_[k] = pdo_from_od(false, k);
    tpdo_[k] = pdo_from_od(true, k);
  }
  refresh_filter();
}

void VirtualDrive::send(const CanFrame& f, FrameBuffer& tx) {
  if (!tx.push(f)) ++dropped_;
}

void VirtualDrive::send_tpdo(const Pdo& p, FrameBuffer& tx) {
  std::uint32_t values[8] = {};
  for (int j = 0; j < p.mapping.count; ++j) {
    const std::uint16_t index = p.mapping.entries[j].index;
    if (index == object::kStatusword) {
      values[j] = statusword_of(state_);
      last_sent_statusword_ = static_cast<std::uint16_t>(values[j]);  // only a PDO that carries it counts
    }
    if (index == object::kPositionActual) values[j] = static_cast<std::uint32_t>(position());
    if (index == object::kTorqueActual) values[j] = static_cast<std::uint16_t>(torque_reading());
  }
  CanFrame f;
  if (encode_pdo(p.cob, p.mapping, values, f)) send(f, tx);
}

// The SDO server: the object table says what exists, who may write it and how many bytes it has
// (CiA 301 abort codes otherwise).
SdoResponse VirtualDrive::serve_sdo(const SdoRequest& req) {
  SdoResponse resp;
  resp.index = req.index;
  resp.subindex = req.subindex;
  auto abort = [&resp](std::uint32_t code) {
    resp.abort = true;
    resp.value = code;
    return resp;
  };
  if (virtual_drive_object(req.index) == nullptr) return abort(kSdoAbortNoObject);
  const OdSubEntry* e = virtual_drive_entry(req.index, req.subindex);
  if (e == nullptr) return abort(kAbortNoSubindex);
  if (!req.write) {
    resp.write = false;
    resp.size = static_cast<std::uint8_t>(od_type_bytes(e->type));
    resp.value = req.index == object::kStatusword       ? statusword_of(state_)
                 : req.index == object::kPositionActual ? static_cast<std::uint32_t>(position())
                 : req.index == kModesDisplay           ? od(object::kModesOfOperation, 0)
                 : req.index == object::kTorqueActual   ? static_cast<std::uint16_t>(torque_reading())
                 : req.index == object::kRatedTorque
                     ? static_cast<std::uint32_t>(std::lround(config_.rated_torque * 1e3))
                     : od(req.index, req.subindex);
    return resp;
  }
  if (e->access != OdAccess::kRw) return abort(kAbortReadOnly);
  if (req.size != od_type_bytes(e->type)) return abort(kAbortLength);
  if ((req.index == object::kModesOfOperation && req.value != 8) ||
      (req.index == kAbortConnectionOption && req.value > 3))
    return abort(kSdoAbortValueRange);
  if (pdo_mapping_object(req.index) && req.subindex == 0) {
    const std::uint32_t code = check_mapping(req.index, req.value);
    if (code != 0) return abort(code);
  }
  if (!write_od(req.index, req.subindex, req.value)) return abort(kSdoAbortNoObject);  // table full
  resp.write = true;
  if (pdo_parameter(req.index)) refresh_pdos();
  if (req.index == kHeartbeatConsumer) consuming_ = false;
  return resp;
}

// CiA 301: a mapping takes effect when its count is written; every entry must name a mappable
// object of that size (an RPDO a writable one) or a dummy, within 64 bits. 0 when it is valid.
std::uint32_t VirtualDrive::check_mapping(std::uint16_t map, std::uint32_t count) const {
  if (count > static_cast<std::uint32_t>(kVirtualDriveMapEntries)) return kSdoAbortValueRange;
  const bool receive = map < 0x1A00;
  std::uint32_t bits = 0;
  for (std::uint32_t j = 1; j <= count; ++j) {
    const std::uint32_t word = od(map, static_cast<std::uint8_t>(j));
    const std::uint16_t index = static_cast<std::uint16_t>(word >> 16);
    const std::uint8_t sub = static_cast<std::uint8_t>(word >> 8), length = static_cast<std::uint8_t>(word);
    if (receive && virtual_drive_dummy(index) && sub == 0) {
      if (length != 8 * od_type_bytes(static_cast<OdType>(index))) return kAbortNotMappable;
    } else {
      const OdSubEntry* e = virtual_drive_entry(index, sub);
      if (e == nullptr || !e->pdo_mappable || length != 8 * od_type_bytes(e->type) ||
          (receive && e->access != OdAccess::kRw))
        return kAbortNotMappable;
    }
    bits += length;
  }
  return bits > 64 ? kAbortPdoLength : 0;
}

// Whether a frame with this identifier can concern this drive (NMT, a heartbeat, its SDO, the SYNC,
// its RPDOs). On a shared bus most frames are the other drives' PDOs: one bit of the filter
// (refresh_filter) refuses them before handle() and its decoders see them.
bool VirtualDrive::addressed(std::uint32_t id) const {
  return id < 2048 && (filter_[id / 32] >> (id % 32) & 1u) != 0;
}

void VirtualDrive::handle(const CanFrame& f, std::uint64_t now, FrameBuffer& tx) {
  const std::uint8_t node = config_.node;
  NmtCommand cmd;
  std::uint8_t other = 0;
  NmtState other_state;
  SdoRequest req;
  if (decode_nmt(f, cmd, other)) {
    if (other != 0 && other != node) return;
    if (cmd == NmtCommand::kResetCommunication || cmd == NmtCommand::kResetNode) {
      nmt_ = NmtState::kPreOperational;
      boot_pending_ = true;
      consuming_ = false;
    } else if (cmd == NmtCommand::kStart) {
      nmt_ = NmtState::kOperational;
    } else if (cmd == NmtCommand::kStop) {
      nmt_ = NmtState::kStopped;
    } else if (cmd == NmtCommand::kPreOperational) {
      nmt_ = NmtState::kPreOperational;
    }
    return;
  }
  if (decode_heartbeat(f, other, other_state)) {
    const std::uint32_t consumer = cached_.heartbeat_consumer;
    if (consumer != 0 && other == ((consumer >> 16) & 0x7F)) {
      master_seen_us_ = now;
      consuming_ = true;  // CiA 301: monitoring starts with the first heartbeat received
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
      resp = serve_sdo(req);
    }
    send(sdo_response_frame(node, resp), tx);
    return;
  }
  if (nmt_ != NmtState::kOperational) return;
  if (f.id() == cached_.sync_cob) {
    // CSP: the new target is reached by linear interpolation over the interpolation period
    // (0x60C2, set by the master to the SYNC period; unset: the time since the last SYNC), from
    // where the command is.
    from_ = command_counts(now);
    target_ = pending_target_;
    period_us_ = cached_.interpolation_us > 0 ? cached_.interpolation_us : (sync_us_ > 0 ? now - sync_us_ : 0);
    segment_speed_ = period_us_ > 0 ? (target_ - from_) / (static_cast<double>(period_us_) * 1e-6) : 0.0;
    sync_us_ = now;
    if (!tpdo_silent_) {
      for (const Pdo& p : tpdo_)
        if (p.enabled && p.type >= 1 && p.type <= 240) send_tpdo(p, tx);
    }
    return;
  }
  for (const Pdo& p : rpdo_) {
    std::uint32_t values[8];
    if (!p.enabled || f.id() != p.cob || !decode_pdo(f, p.mapping, values)) continue;
    for (int j = 0; j < p.mapping.count; ++j) {
      const std::uint16_t index = p.mapping.entries[j].index;
      if (index == object::kTargetPosition) pending_target_ = static_cast<std::int32_t>(values[j]);
      if (index == object::kControlword) {
        controlword_ = static_cast<std::uint16_t>(values[j]);
        if ((controlword_ & 0x06) == 0x02) ++quick_stops_;
        const DriveState next = apply_controlword(state_, controlword_);
        const bool stopping = state_ == DriveState::kOperationEnabled && next == DriveState::kQuickStopActive;
        if (!refuse_ || next == DriveState::kQuickStopActive || next == DriveState::kSwitchOnDisabled) state_ = next;
        if (stopping) begin_quick_stop(now);
      }
      // Any other index (the dummy 0x0007 included) is skipped.
    }
  }
}

// The master's heartbeat stopped for longer than the consumer time: report it (EMCY 0x8130) and
// react as 0x6007 says (1 fault, 2 disable voltage, 3 quick stop; 0 nothing). Only while NMT
// operational, as CiA 402 drives abort the connection.
void VirtualDrive::supervise_master(std::uint64_t now, FrameBuffer& tx) {
  const std::uint32_t consumer = cached_.heartbeat_consumer;
  const std::uint32_t ms = consumer & 0xFFFF;
  if (!consuming_ || ms == 0 || nmt_ != NmtState::kOperational || now - master_seen_us_ <= ms * 1000ull) return;
  consuming_ = false;  // re-armed by the next heartbeat
  ++master_lost_;
  Emergency e;
  e.error_code = kEmcyHeartbeatLost;
  e.error_register = 0x11;  // generic + communication
  send(emcy_frame(config_.node, e), tx);
  const std::uint32_t option = od(kAbortConnectionOption, 0);
  if (option == 1) begin_fault(now);
  if (option == 2) {
    state_ = DriveState::kSwitchOnDisabled;
    velocity_ = 0.0;
  }
  if (option == 3 && state_ == DriveState::kOperationEnabled) {
    state_ = DriveState::kQuickStopActive;
    begin_quick_stop(now);
  }
}

// Moving, and the SYNCs (with the targets they latch) stopped for kSyncLossPeriods periods and at
// least kSyncLossUs: the master is gone or stalled. A fault of the drive's own (EMCY 0x8250, RPDO
// timeout), so its fault reaction brings the motor to rest long before the heartbeat consumer
// would notice. At rest (the segment's speed zero) the drive holds and the consumer decides.
void VirtualDrive::supervise_sync(std::uint64_t now, FrameBuffer& tx) {
  if (state_ != DriveState::kOperationEnabled || period_us_ == 0 || segment_speed_ == 0.0) return;
  const std::uint64_t late = std::max<std::uint64_t>(kSyncLossPeriods * period_us_, kSyncLossUs);
  if (now <= sync_us_ + period_us_ + late) return;
  ++sync_losses_;
  Emergency e;
  e.error_code = kEmcyRpdoTimeout;
  e.error_register = 0x11;  // generic + communication
  send(emcy_frame(config_.node, e), tx);
  begin_fault(now);
}

// CiA 402 fault reaction (0x605E): 2 slows the motor down on the quick-stop ramp in "fault reaction
// active", then "fault"; 0 (or any other) disables the drive function at once (the motor free, held
// only by its brake: modelled as standing still where it is).
void VirtualDrive::begin_fault(std::uint64_t now) {
  // Already faulted (a heartbeat loss after a SYNC loss): the reaction under way is not restarted.
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) return;
  const bool moving = state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive;
  const int option = static_cast<std::int16_t>(od(kFaultReactionOption, 0));
  reaction_ = DriveReaction{};
  reaction_.happened = true;
  reaction_.fault = true;
  reaction_.option = option;
  reaction_.started_us = now;
  reaction_.speed_counts_per_s = moving ? velocity_ : 0.0;
  // A ramp needs a deceleration: without 0x6085 the drive can only disable at once.
  const double ramp = static_cast<double>(od(kQuickStopDeceleration, 0));
  if (option == 2 && moving && velocity_ != 0.0 && ramp > 0.0) {
    state_ = DriveState::kFaultReactionActive;
    reaction_.deceleration = ramp;
    return;
  }
  state_ = DriveState::kFault;
  velocity_ = 0.0;
  reaction_.stopped_us = now;
}

// CiA 402 quick stop option (0x605A), entered from operation enabled: 2 and 6 slow down on the
// quick-stop ramp (2 then switch on disabled, 6 stay in quick stop active); 0 disables at once.
void VirtualDrive::begin_quick_stop(std::uint64_t now) {
  const int option = static_cast<std::int16_t>(od(kQuickStopOption, 0));
  reaction_ = DriveReaction{};
  reaction_.happened = true;
  reaction_.option = option;
  reaction_.started_us = now;
  reaction_.speed_counts_per_s = velocity_;
  const double ramp = static_cast<double>(od(kQuickStopDeceleration, 0));
  if ((option == 2 || option == 6) && velocity_ != 0.0 && ramp > 0.0) {
    reaction_.deceleration = ramp;
    return;
  }
  if (option != 6) state_ = DriveState::kSwitchOnDisabled;
  velocity_ = 0.0;
  reaction_.stopped_us = now;
}

// One step of the ramp: the speed falls by a·dt towards zero (trapezoidal position), and at
// standstill the state the option ends in.
void VirtualDrive::react(std::uint64_t now, double dt) {
  const double a = reaction_.deceleration;
  const double speed = std::fabs(velocity_);
  const double next = speed > a * dt ? speed - a * dt : 0.0;
  const double sign = velocity_ < 0.0 ? -1.0 : 1.0;
  const double moved = sign * (next < speed ? (speed + next) * 0.5 * (speed - next) / a : 0.0);
  position_ += moved;
  reaction_.distance_counts += moved;
  velocity_ = sign * next;
  if (next > 0.0) return;
  reaction_.stopped_us = now;
  if (state_ == DriveState::kFaultReactionActive) state_ = DriveState::kFault;
  if (state_ == DriveState::kQuickStopActive && reaction_.option == 2) state_ = DriveState::kSwitchOnDisabled;
}

// 0x6077: the motor holds the cable's tension through the drum and the gear, and overcomes the
// winch's friction when it turns (Coulomb against the motion, viscous with it); the current loop's
// noise on top, rounded to a per mille of the rated torque and saturated at ±32767 as INTEGER16.
// Positive winds the cable in. Disabled (no current), the motor holds nothing: 0 plus the noise.
void VirtualDrive::sense_torque() {
  const bool powered = state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive ||
                       state_ == DriveState::kFaultReactionActive;
  // The motor's speed winding in (rad/s): counts fall as the cable winds in when length_sign is +1.
  const double omega_in = -config_.length_sign * velocity_ * 2.0 * kPi / config_.counts_per_rev;
  const double coulomb = omega_in > 0.0 ? config_.coulomb_friction : omega_in < 0.0 ? -config_.coulomb_friction : 0.0;
  sensed_tension_ = tension_;
  motor_torque_ = powered ? tension_ * config_.torque_per_newton + coulomb + config_.viscous_friction * omega_in : 0.0;
  torque_sampled_ = false;
}

std::int16_t VirtualDrive::torque_reading() const {
  if (torque_sampled_) return torque_permille_;
  double permille = 1000.0 * motor_torque_ / config_.rated_torque;
  if (config_.torque_noise > 0.0) permille += config_.torque_noise * gauss_(noise_);
  permille = std::fmax(-32767.0, std::fmin(32767.0, std::round(permille)));
  torque_permille_ = static_cast<std::int16_t>(permille);
  torque_sampled_ = true;
  return torque_permille_;
}

void VirtualDrive::process(std::uint64_t now, const CanFrame* rx, int rx_count, FrameBuffer& tx) {
  const double dt = last_us_ == 0 ? 0.0 : (now - last_us_) * 1e-6;
  last_us_ = now;
  if (reboot_pending_) {
    // A power cycle: what the master wrote is gone (objects at their factory values, the
    // reactions 0x605A/0x605E/0x6085 and the heartbeat consumer among them), the motor stands.
    reboot_pending_ = false;
    state_ = DriveState::kSwitchOnDisabled;
    nmt_ = NmtState::kPreOperational;
    boot_pending_ = true;
    consuming_ = false;
    od_count_ = 0;
    velocity_ = segment_speed_ = 0.0;
    target_ = pending_target_ = static_cast<std::int32_t>(position_);
    from_ = position_;
    period_us_ = sync_us_ = 0;
    refresh_pdos();
    refresh_cached_objects();
  }
  for (int k = 0; k < rx_count; ++k)
    if (addressed(rx[k].id())) handle(rx[k], now, tx);
  if (boot_pending_) {
    boot_pending_ = false;
    send(heartbeat_frame(config_.node, NmtState::kBootUp), tx);
    next_heartbeat_us_ = now;
  }
  if (pending_emcy_ >= 0) {
    Emergency e;
    e.error_code = static_cast<std::uint16_t>(pending_emcy_);
    e.error_register = 0x01;
    send(emcy_frame(config_.node, e), tx);
    begin_fault(now);
    pending_emcy_ = -1;
  }
  supervise_master(now, tx);
  supervise_sync(now, tx);
  // CSP following of the interpolated command (first order when a lag is set), rate limited, only
  // when enabled. Otherwise the command stays where the motor is (no jump on enable).
  if (state_ == DriveState::kOperationEnabled && !frozen_ && dt > 0.0) {
    const double command = command_counts(now);
    const double error = command - position_;
    double step = config_.time_constant_s > 0.0 ? error * std::min(1.0, dt / config_.time_constant_s) : error;
    const double limit = config_.max_counts_per_s * dt;
    step = std::max(-limit, std::min(limit, step));
    position_ += step;
    velocity_ = step / dt;
  } else if (velocity_ != 0.0 && reaction_.deceleration > 0.0 && reaction_.stopped_us == 0 && dt > 0.0 &&
             (state_ == DriveState::kFaultReactionActive || state_ == DriveState::kQuickStopActive)) {
    react(now, dt);  // the drive's own ramp, without its master's targets
    from_ = position_;
    period_us_ = 0;
  } else {
    velocity_ = 0.0;
    from_ = position_;
    period_us_ = 0;
    // A fault reaction always ends: at standstill (the ramp over, or none to run) the drive is in fault.
    if (state_ == DriveState::kFaultReactionActive) {
      state_ = DriveState::kFault;
      if (reaction_.stopped_us == 0) reaction_.stopped_us = now;
    }
  }
  sense_torque();
  // Event-driven TPDOs (type 254/255): on entering operational and whenever the statusword changes.
  const bool operational = nmt_ == NmtState::kOperational;
  if (operational && !tpdo_silent_) {
    for (const Pdo& p : tpdo_)
      if (p.enabled && p.type >= 254 && (!was_operational_ || statusword_of(state_) != last_sent_statusword_))
        send_tpdo(p, tx);
  }
  was_operational_ = operational;
  const std::uint32_t period_ms = cached_.heartbeat_producer_ms;
  if (period_ms > 0 && !heartbeat_stopped_ && now >= next_heartbeat_us_ && nmt_ != NmtState::kBootUp) {
    next_heartbeat_us_ = now + period_ms * 1000ull;
    send(heartbeat_frame(config_.node, nmt_), tx);
  }
}

}  // namespace cdpr::host
