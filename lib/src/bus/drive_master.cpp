#include "cdpr/bus/drive_master.hpp"

#include <cmath>
#include <initializer_list>

namespace cdpr::bus {

namespace {
PdoMapping mapping(std::initializer_list<PdoEntry> entries) {
  PdoMapping m;
  for (const PdoEntry& e : entries) m.entries[m.count++] = e;
  return m;
}
constexpr PdoEntry kTarget{object::kTargetPosition, 0, 32}, kDummy{kDummyUnsigned32, 0, 32};
constexpr PdoEntry kStatuswordEntry{object::kStatusword, 0, 16}, kPosition{object::kPositionActual, 0, 32};
constexpr std::uint16_t kHeartbeatConsumer = 0x1016;
constexpr std::uint16_t kAbortConnectionOption = 0x6007;  // CiA 402: reaction to a lost master
constexpr std::uint32_t kAbortWithFault = 1;
}  // namespace

const char* master_state_name(MasterState s) {
  switch (s) {
    case MasterState::kIdle: return "idle";
    case MasterState::kBooting: return "booting";
    case MasterState::kConfiguring: return "configuring";
    case MasterState::kEnabling: return "enabling";
    case MasterState::kOperational: return "operational";
    case MasterState::kFault: return "fault";
    case MasterState::kStopped: return "stopped";
  }
  return "?";
}

const char* fault_cause_name(FaultCause c) {
  switch (c) {
    case FaultCause::kNone: return "none";
    case FaultCause::kEmergency: return "emergency message";
    case FaultCause::kStatuswordFault: return "statusword reports a fault";
    case FaultCause::kHeartbeatTimeout: return "heartbeat timeout";
    case FaultCause::kUnexpectedBootUp: return "unexpected boot-up";
    case FaultCause::kFollowingError: return "following error";
    case FaultCause::kMissedTpdo: return "missed TPDOs";
    case FaultCause::kSdoAbort: return "SDO abort";
    case FaultCause::kSdoTimeout: return "SDO timeout";
    case FaultCause::kBootTimeout: return "no boot-up";
    case FaultCause::kEnableTimeout: return "enable timeout";
    case FaultCause::kTxOverflow: return "transmit buffer overflow";
    case FaultCause::kBusOff: return "bus off";
    case FaultCause::kControllerStop: return "stopped by the controller";
  }
  return "?";
}

Status DriveMaster::init(const MasterConfig& config) {
  if (config.drives < 1 || config.drives > kMaxDrives || config.sync_period_us < 100 || config.max_missed_tpdos < 1)
    return Status::kInvalidArgument;
  if (config.master_node_id < 1 || config.master_node_id > 127 || config.master_heartbeat_ms == 0 ||
      (config.drive_consumer_ms != 0 && config.drive_consumer_ms <= config.master_heartbeat_ms))
    return Status::kInvalidArgument;
  for (int i = 0; i < config.drives; ++i) {
    const int id = config.drive[i].winch.params.node_id;
    if (id < 1 || id > 127 || id == config.master_node_id) return Status::kInvalidArgument;
    const double window = config.drive[i].winch.params.following_error * std::fabs(config.drive[i].winch.counts_per_metre());
    if (!(window >= 1.0) || !(window < 2147483647.0)) return Status::kInvalidArgument;  // at least a count
    for (int j = 0; j < i; ++j)
      if (config.drive[j].winch.params.node_id == id) return Status::kInvalidArgument;
  }
  config_ = config;
  for (int i = 0; i < config.drives; ++i)
    following_window_[i] = static_cast<std::int64_t>(
        std::llround(config.drive[i].winch.params.following_error * std::fabs(config.drive[i].winch.counts_per_metre())));
  state_ = MasterState::kIdle;
  fault_ = Fault{};
  counters_ = MasterCounters{};
  for (int i = 0; i < kMaxDrives; ++i) {
    drives_[i] = DriveStatus{};
    sdo_count_[i] = sdo_next_[i] = 0;
    sdo_waiting_[i] = false;
    controlword_dirty_[i] = false;
  }
  started_ = pending_reset_ = pending_shutdown_ = quick_stop_pending_ = false;
  tpdo1_ = config.packed ? mapping({kPosition}) : mapping({kStatuswordEntry, kPosition});
  tpdo2_ = mapping({kStatuswordEntry});
  return Status::kOk;
}

PdoMapping DriveMaster::rpdo1_mapping(int i) const {
  if (!config_.packed) return mapping({kTarget});
  return i % 2 == 0 ? mapping({kTarget, kDummy}) : mapping({kDummy, kTarget});
}

PdoMapping DriveMaster::target_frame_mapping(int i) const {
  if (!config_.packed) return mapping({kTarget});
  return i + 1 < config_.drives ? mapping({kTarget, kTarget}) : mapping({kTarget, kDummy});
}

Status DriveMaster::start() {
  if (config_.drives < 1) return Status::kWrongState;
  started_ = true;
  return Status::kOk;
}

void DriveMaster::enter(MasterState s) {
  if (s != state_) ++counters_.transitions;
  state_ = s;
  state_since_us_ = now_us_;
}

int DriveMaster::drive_of(std::uint8_t node) const {
  for (int i = 0; i < config_.drives; ++i)
    if (config_.drive[i].winch.params.node_id == node) return i;
  return -1;
}

void DriveMaster::build_configuration(int i) {
  const std::uint8_t node = static_cast<std::uint8_t>(config_.drive[i].winch.params.node_id);
  int n = 0;
  auto add = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
    if (n < kMaxConfigSdos) sdo_queue_[i][n++] = Sdo{index, sub, value, size};
  };
  add(object::kModesOfOperation, 0, static_cast<std::uint8_t>(kModeCyclicSynchronousPosition), 1);
  // Interpolation period = SYNC period, as value × 10^index s (index −4: 100 µs units).
  add(object::kInterpolationPeriod, 1, config_.sync_period_us / 100, 1);
  add(object::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-4), 1);
  // Every PDO is configured the CiA 301 way: COB-ID disabled (bit 31), mapping cleared, entries
  // written, count set, transmission type, COB-ID enabled.
  auto add_pdo = [&](std::uint16_t comm, std::uint16_t map, std::uint32_t cob, const PdoMapping& m, std::uint8_t type) {
    add(comm, 1, 0x80000000u | cob, 4);
    add(map, 0, 0, 1);
    for (int k = 0; k < m.count; ++k) add(map, static_cast<std::uint8_t>(k + 1), m.mapping_word(k), 4);
    add(map, 0, static_cast<std::uint32_t>(m.count), 1);
    add(comm, 2, type, 1);
    add(comm, 1, cob, 4);
  };
  // RPDO1: target position, taken at SYNC. Packed: drives 2k and 2k+1 share the COB-ID of drive 2k,
  // the first maps the low half, the second the high half, each with a dummy for the other.
  const bool packed = config_.packed;
  const std::uint32_t rpdo1 =
      kRpdo1Base + static_cast<std::uint32_t>(config_.drive[packed ? i - (i % 2) : i].winch.params.node_id);
  add_pdo(object::kRpdo1Communication, object::kRpdo1Mapping, rpdo1, rpdo1_mapping(i), 1);
  // RPDO2: controlword, acted on at once.
  add_pdo(object::kRpdo1Communication + 1, object::kRpdo1Mapping + 1, kRpdo2Base + node,
          mapping({{object::kControlword, 0, 16}}), 255);
  // TPDO1 on every SYNC: statusword + position actual, or (lean) position only.
  add_pdo(object::kTpdo1Communication, object::kTpdo1Mapping, kTpdo1Base + node, tpdo1_, 1);
  // TPDO2 (lean layout): statusword, sent by the drive when it changes.
  if (packed) add_pdo(object::kTpdo1Communication + 1, object::kTpdo1Mapping + 1, kTpdo2Base + node, tpdo2_, 255);
  // The master's heartbeat watched by the drive; its loss is a fault (the drive's fault reaction
  // stops the winch): the drives stop when the controller dies.
  if (config_.drive_consumer_ms > 0) {
    add(kHeartbeatConsumer, 1,
        (static_cast<std::uint32_t>(config_.master_node_id) << 16) | config_.drive_consumer_ms, 4);
    add(kAbortConnectionOption, 0, kAbortWithFault, 2);
  }
  add(object::kHeartbeatProducer, 0, config_.heartbeat_period_ms, 2);
  sdo_count_[i] = n;
  sdo_next_[i] = 0;
  sdo_waiting_[i] = false;
}

void DriveMaster::raise(FaultCause cause, int drive, std::uint32_t detail, std::uint64_t now) {
  if (state_ == MasterState::kFault) return;  // the first cause is the one latched
  fault_ = Fault{cause, drive, detail, now};
  quick_stop_pending_ = true;
  enter(MasterState::kFault);
}

bool DriveMaster::send(FrameBuffer& tx, const CanFrame& f) {
  if (tx.push(f)) return true;
  raise(FaultCause::kTxOverflow, -1, static_cast<std::uint32_t>(tx.count), now_us_);
  return false;
}

void DriveMaster::send_controlword(FrameBuffer& tx, int i, std::uint16_t cw) {
  std::uint8_t b[2];
  put_u16(b, cw);
  controlword_[i] = cw;
  send(tx, make_frame(kRpdo2Base + static_cast<std::uint32_t>(config_.drive[i].winch.params.node_id), b, 2));
}

void DriveMaster::send_targets(FrameBuffer& tx) {
  const int step = config_.packed ? 2 : 1;
  for (int i = 0; i < config_.drives; i += step) {
    const std::uint32_t values[2] = {static_cast<std::uint32_t>(drives_[i].target_counts),
                                     i + 1 < config_.drives ? static_cast<std::uint32_t>(drives_[i + 1].target_counts) : 0u};
    CanFrame f;
    encode_pdo(kRpdo1Base + static_cast<std::uint32_t>(config_.drive[i].winch.params.node_id), target_frame_mapping(i),
               values, f);
    send(tx, f);
  }
}

void DriveMaster::handle(const CanFrame& f, std::uint64_t now) {
  if (f.is_error()) {
    ++counters_.error_frames;
    if ((f.can_id & kCanErrBusOff) && state_ != MasterState::kIdle && state_ != MasterState::kStopped)
      raise(FaultCause::kBusOff, -1, f.can_id, now);
    return;
  }
  if (f.is_remote() || f.is_extended()) {
    ++counters_.ignored_frames;
    return;
  }
  const std::uint32_t id = f.id();
  std::uint8_t node = 0;
  NmtState nmt;
  Emergency emcy;
  SdoResponse sdo;
  if (decode_heartbeat(f, node, nmt)) {
    const int i = drive_of(node);
    if (i < 0) { ++counters_.ignored_frames; return; }
    drives_[i].last_heartbeat_us = now;
    if (nmt == NmtState::kBootUp) {
      if (state_ == MasterState::kBooting) {
        drives_[i].booted = true;
      } else if (state_ == MasterState::kConfiguring || state_ == MasterState::kEnabling ||
                 state_ == MasterState::kOperational) {
        raise(FaultCause::kUnexpectedBootUp, i, 0, now);
      }
    }
    return;
  }
  if (id > kEmcyBase && id <= kEmcyBase + 127 && f.len == 8 && decode_emcy(f, node, emcy)) {
    const int i = drive_of(node);
    if (i < 0) { ++counters_.ignored_frames; return; }
    if (emcy.error_code != 0 && state_ != MasterState::kIdle) raise(FaultCause::kEmergency, i, emcy.error_code, now);
    return;
  }
  const bool tpdo1 = id > kTpdo1Base && id <= kTpdo1Base + 127;
  const bool tpdo2 = config_.packed && id > kTpdo2Base && id <= kTpdo2Base + 127;
  if (tpdo1 || tpdo2) {
    const int i = drive_of(static_cast<std::uint8_t>(id - (tpdo1 ? kTpdo1Base : kTpdo2Base)));
    const PdoMapping& m = tpdo2 ? tpdo2_ : tpdo1_;
    std::uint32_t values[8];
    if (i < 0 || !decode_pdo(f, m, values)) { ++counters_.ignored_frames; return; }
    DriveStatus& d = drives_[i];
    for (int k = 0; k < m.count; ++k) {
      if (m.entries[k].index == object::kStatusword) d.statusword = static_cast<std::uint16_t>(values[k]);
      if (m.entries[k].index == object::kPositionActual) d.actual_counts = static_cast<std::int32_t>(values[k]);
    }
    if (tpdo1) {
      // Packed: the position counts once a statusword (TPDO2) has been seen since the enable began.
      d.position_known = config_.packed ? d.statusword_known : true;
      d.missed_tpdos = 0;
    } else {
      d.statusword_known = true;
    }
    d.state = decode_statusword(d.statusword);
    if ((d.state == DriveState::kFault || d.state == DriveState::kFaultReactionActive) &&
        (state_ == MasterState::kEnabling || state_ == MasterState::kOperational))
      raise(FaultCause::kStatuswordFault, i, d.statusword, now);
    return;
  }
  if (id > kSdoTxBase && id <= kSdoTxBase + 127 && decode_sdo_response(f, node, sdo)) {
    const int i = drive_of(node);
    if (i < 0 || !sdo_waiting_[i] || state_ != MasterState::kConfiguring) { ++counters_.unexpected_sdo; return; }
    const Sdo& want = sdo_queue_[i][sdo_next_[i]];
    if (sdo.index != want.index || sdo.subindex != want.subindex) { ++counters_.unexpected_sdo; return; }
    if (sdo.abort) {
      raise(FaultCause::kSdoAbort, i, sdo.value, now);
      return;
    }
    sdo_waiting_[i] = false;
    ++sdo_next_[i];
    return;
  }
  ++counters_.ignored_frames;
}

Status DriveMaster::set_target_lengths(const double* lengths, int count) {
  if (count != config_.drives) return Status::kInvalidArgument;
  if (state_ != MasterState::kOperational) return Status::kWrongState;
  std::int32_t next[kMaxDrives];
  for (int i = 0; i < count; ++i) {
    const Status st = config_.drive[i].winch.to_counts(lengths[i], next[i]);
    if (st != Status::kOk) return st;
  }
  for (int i = 0; i < count; ++i) drives_[i].target_counts = next[i];
  return Status::kOk;
}

Status DriveMaster::quick_stop(std::uint32_t detail) {
  if (state_ == MasterState::kIdle || state_ == MasterState::kStopped) return Status::kWrongState;
  raise(FaultCause::kControllerStop, -1, detail, now_us_);
  return Status::kOk;
}

Status DriveMaster::reset_fault() {
  if (state_ != MasterState::kFault) return Status::kWrongState;
  pending_reset_ = true;
  return Status::kOk;
}

Status DriveMaster::shutdown() {
  pending_shutdown_ = true;
  return Status::kOk;
}

Status DriveMaster::process(std::uint64_t now, const CanFrame* rx, int rx_count, FrameBuffer& tx) {
  now_us_ = now;
  for (int k = 0; k < rx_count; ++k) handle(rx[k], now);
  const int n = config_.drives;

  if (pending_shutdown_) {
    pending_shutdown_ = false;
    for (int i = 0; i < n; ++i) send_controlword(tx, i, controlword::kDisableVoltage);
    send(tx, nmt_frame(NmtCommand::kStop, 0));
    enter(MasterState::kStopped);
    return Status::kOk;
  }
  if (started_ && state_ == MasterState::kIdle) {
    started_ = false;
    for (int i = 0; i < n; ++i) drives_[i] = DriveStatus{};
    send(tx, nmt_frame(NmtCommand::kResetCommunication, 0));
    enter(MasterState::kBooting);
    next_heartbeat_us_ = now;
    return Status::kOk;
  }
  // The master's own heartbeat, from the bring-up on: pre-operational until NMT start.
  if (state_ != MasterState::kIdle && state_ != MasterState::kStopped && now >= next_heartbeat_us_) {
    const bool before_start = state_ == MasterState::kBooting || state_ == MasterState::kConfiguring;
    send(tx, heartbeat_frame(config_.master_node_id, before_start ? NmtState::kPreOperational : NmtState::kOperational));
    next_heartbeat_us_ += config_.master_heartbeat_ms * 1000ull;
    if (next_heartbeat_us_ <= now) next_heartbeat_us_ = now + config_.master_heartbeat_ms * 1000ull;
  }

  // Supervision of heartbeats once the drives produce them, and of TPDOs once SYNC runs.
  if (state_ == MasterState::kEnabling || state_ == MasterState::kOperational) {
    for (int i = 0; i < n; ++i) {
      if (now - drives_[i].last_heartbeat_us > config_.heartbeat_timeout_us)
        raise(FaultCause::kHeartbeatTimeout, i, static_cast<std::uint32_t>(now - drives_[i].last_heartbeat_us), now);
    }
  }

  switch (state_) {
    case MasterState::kIdle:
    case MasterState::kStopped:
      break;
    case MasterState::kBooting: {
      bool all = true;
      for (int i = 0; i < n; ++i) all = all && drives_[i].booted;
      if (all) {
        for (int i = 0; i < n; ++i) build_configuration(i);
        enter(MasterState::kConfiguring);
      } else if (now - state_since_us_ > config_.boot_timeout_us) {
        int missing = 0;
        while (missing < n && drives_[missing].booted) ++missing;
        raise(FaultCause::kBootTimeout, missing, 0, now);
      }
      break;
    }
    case MasterState::kConfiguring: {
      bool done = true;
      for (int i = 0; i < n; ++i) {
        if (sdo_next_[i] >= sdo_count_[i]) continue;
        done = false;
        if (sdo_waiting_[i]) {
          if (now - sdo_sent_us_[i] > config_.sdo_timeout_us) {
            raise(FaultCause::kSdoTimeout, i, sdo_queue_[i][sdo_next_[i]].index, now);
            break;
          }
          continue;
        }
        const Sdo& s = sdo_queue_[i][sdo_next_[i]];
        SdoRequest r;
        r.write = true;
        r.index = s.index;
        r.subindex = s.subindex;
        r.value = s.value;
        r.size = s.size;
        send(tx, sdo_request_frame(static_cast<std::uint8_t>(config_.drive[i].winch.params.node_id), r));
        sdo_waiting_[i] = true;
        sdo_sent_us_[i] = now;
      }
      if (done && state_ == MasterState::kConfiguring) {
        send(tx, nmt_frame(NmtCommand::kStart, 0));
        for (int i = 0; i < n; ++i) {
          drives_[i].last_heartbeat_us = now;
          drives_[i].position_known = false;
          drives_[i].missed_tpdos = 0;
        }
        next_sync_us_ = now;
        enter(MasterState::kEnabling);
      }
      break;
    }
    case MasterState::kEnabling:
    case MasterState::kOperational:
    case MasterState::kFault:
      break;
  }

  // The cyclic part: at each SYNC period, targets (RPDO1), controlwords (RPDO2) and SYNC.
  if ((state_ == MasterState::kEnabling || state_ == MasterState::kOperational || state_ == MasterState::kFault) &&
      now >= next_sync_us_) {
    next_sync_us_ += config_.sync_period_us;
    if (next_sync_us_ <= now) next_sync_us_ = now + config_.sync_period_us;  // missed cycles are skipped
    // A drive that sent nothing since the last SYNC missed a TPDO.
    if (state_ != MasterState::kFault && counters_.syncs > 1) {
      for (int i = 0; i < n; ++i) {
        if (++drives_[i].missed_tpdos > config_.max_missed_tpdos)
          raise(FaultCause::kMissedTpdo, i, static_cast<std::uint32_t>(drives_[i].missed_tpdos), now);
      }
    }
    if (state_ == MasterState::kEnabling) {
      bool all_enabled = true, all_known = true;
      for (int i = 0; i < n; ++i) all_known = all_known && drives_[i].position_known;
      if (all_known) {
        for (int i = 0; i < n; ++i) {
          DriveStatus& d = drives_[i];
          if (d.state != DriveState::kOperationEnabled) {
            d.target_counts = d.actual_counts;  // no jump on enable
            all_enabled = false;
            const std::uint16_t cw = controlword_towards_enabled(d.state);
            if (cw != controlword_[i] || d.state != DriveState::kOperationEnabled) send_controlword(tx, i, cw);
          }
        }
        send_targets(tx);
        if (all_enabled) enter(MasterState::kOperational);
      } else {
        all_enabled = false;
      }
      if (!all_enabled && now - state_since_us_ > config_.enable_timeout_us) {
        int slow = 0;
        while (slow < n && drives_[slow].state == DriveState::kOperationEnabled) ++slow;
        raise(FaultCause::kEnableTimeout, slow < n ? slow : -1, 0, now);
      }
    } else if (state_ == MasterState::kOperational) {
      for (int i = 0; i < n; ++i) {
        const DriveStatus& d = drives_[i];
        // In 64 bits: a drive may report any int32 position (found by the fuzzer).
        const std::int64_t err = static_cast<std::int64_t>(d.target_counts) - d.actual_counts;
        const std::int64_t magnitude = err < 0 ? -err : err;
        if (magnitude > following_window_[i])
          raise(FaultCause::kFollowingError, i,
                static_cast<std::uint32_t>(magnitude > 0xFFFFFFFFll ? 0xFFFFFFFFll : magnitude), now);
      }
      if (state_ == MasterState::kOperational) send_targets(tx);
    }
    if (state_ == MasterState::kFault && pending_reset_) {
      pending_reset_ = false;
      quick_stop_pending_ = false;
      for (int i = 0; i < n; ++i) {
        const bool faulted = drives_[i].state == DriveState::kFault;
        send_controlword(tx, i, faulted ? controlword::kFaultReset : controlword::kDisableVoltage);
        drives_[i].position_known = false;
        drives_[i].missed_tpdos = 0;
        drives_[i].last_heartbeat_us = now;
      }
      fault_ = Fault{};
      enter(MasterState::kEnabling);
    }
    send(tx, sync_frame());
    ++counters_.syncs;
  }
  // A fault quick-stops every drive in the cycle it is seen, SYNC or not.
  if (quick_stop_pending_) {
    quick_stop_pending_ = false;
    for (int i = 0; i < n; ++i) send_controlword(tx, i, controlword::kQuickStop);
  }
  return Status::kOk;
}

}  // namespace cdpr::bus
