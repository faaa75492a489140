#include "cdpr/bus/drive_master.hpp"

namespace cdpr::bus {

Status DriveMaster::init(const MasterConfig& config) {
  const Status st = check_master_config(config);
  if (st != Status::kOk) return st;
  for (int i = 0; i < config.drives; ++i) {  // the bring-up writes fit (checked before anything changes)
    SdoConfigurator trial;
    const Status built = build_drive_configuration(config, i, trial);
    if (built != Status::kOk) return built;
  }
  config_ = config;
  master_.reset();
  heartbeat_.configure(config.master_node_id, config.master_heartbeat_ms);
  for (int i = 0; i < kMaxDrives; ++i) {
    drives_[i].configure(i < config.drives ? config.drive[i] : DriveConfig{}, config.packed, config.sync_period_us);
    consumers_[i].reset();
    if (i < config.drives) {
      (void)build_drive_configuration(config, i, sdo_[i]);
    } else {
      sdo_[i].clear(0);
    }
  }
  started_ = pending_reset_ = pending_shutdown_ = reconfigure_ = false;
  tpdo1_ = tpdo1_mapping(config);
  tpdo2_ = tpdo2_mapping();
  return Status::kOk;
}

Status DriveMaster::start() {
  if (config_.drives < 1) return Status::kWrongState;
  started_ = true;
  return Status::kOk;
}

int DriveMaster::drive_of(std::uint8_t node) const {
  for (int i = 0; i < config_.drives; ++i)
    if (drives_[i].node() == node) return i;
  return -1;
}

void DriveMaster::send_targets() {
  const int step = config_.packed ? 2 : 1;
  for (int i = 0; i < config_.drives; i += step) {
    const std::uint32_t values[2] = {
        static_cast<std::uint32_t>(drives_[i].status().target_counts),
        i + 1 < config_.drives ? static_cast<std::uint32_t>(drives_[i + 1].status().target_counts) : 0u};
    CanFrame f;
    encode_pdo(kRpdo1Base + drives_[i].node(), target_frame_mapping(config_, i), values, f);
    master_.send(f);
  }
}

void DriveMaster::handle(const CanFrame& f, std::uint64_t now) {
  MasterCounters& counters = master_.counters();
  if (f.is_error()) {
    ++counters.error_frames;
    if ((f.can_id & kCanErrBusOff) && !master_.in(MasterState::kIdle, MasterState::kStopped))
      master_.raise(FaultCause::kBusOff, -1, f.can_id);
    return;
  }
  if (f.is_remote() || f.is_extended()) {
    ++counters.ignored_frames;
    return;
  }
  const std::uint32_t id = f.id();
  std::uint8_t node = 0;
  NmtState nmt;
  Emergency emcy;
  SdoResponse sdo;
  if (decode_heartbeat(f, node, nmt)) {
    const int i = drive_of(node);
    if (i < 0)
      ++counters.ignored_frames;
    else
      handle_heartbeat(i, nmt, now);
    return;
  }
  if (id > kEmcyBase && id <= kEmcyBase + 127 && f.len == 8 && decode_emcy(f, node, emcy)) {
    const int i = drive_of(node);
    if (i < 0)
      ++counters.ignored_frames;
    else if (emcy.error_code != 0 && master_.state() != MasterState::kIdle)
      master_.raise(FaultCause::kEmergency, i, emcy.error_code);
    return;
  }
  const bool tpdo1 = id > kTpdo1Base && id <= kTpdo1Base + 127;
  const bool tpdo2 = config_.packed && id > kTpdo2Base && id <= kTpdo2Base + 127;
  if (tpdo1 || tpdo2) {
    handle_tpdo(f, tpdo1);
    return;
  }
  if (id > kSdoTxBase && id <= kSdoTxBase + 127 && decode_sdo_response(f, node, sdo)) {
    handle_sdo(node, sdo);
    return;
  }
  ++counters.ignored_frames;
}

void DriveMaster::handle_heartbeat(int i, NmtState nmt, std::uint64_t now) {
  if (!consumers_[i].on_heartbeat(nmt, now)) return;  // (only a boot-up needs more)
  if (master_.state() == MasterState::kBooting) {
    consumers_[i].set_booted();
    return;
  }
  if (master_.in(MasterState::kIdle, MasterState::kStopped)) return;
  // Configuring, enabling, operational or already faulted: the drive lost what it was told
  // (a reboot during the stop of another fault counts too), and only a whole bring-up restores it.
  reconfigure_ = true;
  if (master_.state() != MasterState::kFault) master_.raise(FaultCause::kUnexpectedBootUp, i, 0);
}

void DriveMaster::handle_tpdo(const CanFrame& f, bool on_sync) {
  const int i = drive_of(static_cast<std::uint8_t>(f.id() - (on_sync ? kTpdo1Base : kTpdo2Base)));
  const PdoMapping& m = on_sync ? tpdo1_ : tpdo2_;
  std::uint32_t values[8];
  if (i < 0 || !decode_pdo(f, m, values)) {
    ++master_.counters().ignored_frames;
    return;
  }
  const bool faulted = drives_[i].on_tpdo(m, values, on_sync);
  if (faulted && master_.in(MasterState::kEnabling, MasterState::kOperational))
    master_.raise(FaultCause::kStatuswordFault, i, drives_[i].status().statusword);
}

void DriveMaster::handle_sdo(std::uint8_t node, const SdoResponse& r) {
  const int i = drive_of(node);
  if (i < 0 || master_.state() != MasterState::kConfiguring || !sdo_[i].on_response(r, i, master_))
    ++master_.counters().unexpected_sdo;
}

Status DriveMaster::set_target_lengths(const double* lengths, int count) {
  if (count != config_.drives) return Status::kInvalidArgument;
  if (master_.state() != MasterState::kOperational) return Status::kWrongState;
  std::int32_t next[kMaxDrives];
  for (int i = 0; i < count; ++i) {
    const Status st = drives_[i].winch().to_counts(lengths[i], next[i]);
    if (st != Status::kOk) return st;
  }
  for (int i = 0; i < count; ++i) drives_[i].set_target(next[i]);
  return Status::kOk;
}

Status DriveMaster::quick_stop(std::uint32_t detail) {
  if (master_.in(MasterState::kIdle, MasterState::kStopped)) return Status::kWrongState;
  master_.raise(FaultCause::kControllerStop, -1, detail);
  return Status::kOk;
}

Status DriveMaster::reset_fault() {
  if (master_.state() != MasterState::kFault) return Status::kWrongState;
  pending_reset_ = true;
  return Status::kOk;
}

Status DriveMaster::shutdown() {
  pending_shutdown_ = true;
  return Status::kOk;
}

Status DriveMaster::process(std::uint64_t now, const CanFrame* rx, int rx_count, FrameBuffer& tx) {
  master_.begin_cycle(now, &tx);
  for (int k = 0; k < rx_count; ++k) handle(rx[k], now);
  const int n = config_.drives;
  if (pending_shutdown_) {
    pending_shutdown_ = false;
    for (int i = 0; i < n; ++i) drives_[i].send_controlword(master_, controlword::kDisableVoltage);
    master_.send(nmt_frame(NmtCommand::kStop, 0));
    master_.enter(MasterState::kStopped);
  } else if (started_ && master_.state() == MasterState::kIdle) {
    begin_bring_up(now);
  } else {
    // The master's own heartbeat, from the bring-up on: pre-operational until NMT start.
    if (!master_.in(MasterState::kIdle, MasterState::kStopped))
      heartbeat_.process(now,
                         master_.in(MasterState::kBooting, MasterState::kConfiguring) ? NmtState::kPreOperational
                                                                                      : NmtState::kOperational,
                         master_);
    // The drives' heartbeats are watched once they produce them (configured, started).
    if (master_.in(MasterState::kEnabling, MasterState::kOperational))
      for (int i = 0; i < n; ++i) consumers_[i].process(now, config_.heartbeat_timeout_us, i, master_);
    if (master_.state() == MasterState::kBooting)
      process_booting(now);
    else if (master_.state() == MasterState::kConfiguring)
      process_configuring(now);
    // The cyclic part, every cycle (one cycle is one SYNC period): targets (RPDO1), controlwords
    // (RPDO2), then SYNC.
    if (master_.in(MasterState::kEnabling, MasterState::kOperational) || master_.state() == MasterState::kFault)
      process_sync(now);
    // A fault quick-stops every drive in the cycle it is seen, SYNC or not.
    if (master_.take_quick_stop())
      for (int i = 0; i < n; ++i) drives_[i].send_controlword(master_, controlword::kQuickStop);
  }
  master_.begin_cycle(now, nullptr);  // nothing is sent between cycles
  return Status::kOk;
}

void DriveMaster::begin_bring_up(std::uint64_t now) {
  started_ = false;
  for (int i = 0; i < config_.drives; ++i) {
    drives_[i].reset();
    consumers_[i].reset();
  }
  master_.send(nmt_frame(NmtCommand::kResetCommunication, 0));
  master_.enter(MasterState::kBooting);
  heartbeat_.start(now);
}

void DriveMaster::process_booting(std::uint64_t now) {
  const int n = config_.drives;
  bool all = true;
  for (int i = 0; i < n; ++i) all = all && consumers_[i].booted();
  if (all) {
    for (int i = 0; i < n; ++i) (void)build_drive_configuration(config_, i, sdo_[i]);  // (fits: checked by init)
    master_.enter(MasterState::kConfiguring);
  } else if (now - master_.state_since() > config_.boot_timeout_us) {
    int missing = 0;
    while (missing < n && consumers_[missing].booted()) ++missing;
    master_.raise(FaultCause::kBootTimeout, missing, 0);
  }
}

void DriveMaster::process_configuring(std::uint64_t now) {
  const int n = config_.drives;
  bool done = true;
  for (int i = 0; i < n; ++i) {
    const SdoConfigurator::Progress step = sdo_[i].process(now, config_.sdo_timeout_us, i, master_);
    if (step == SdoConfigurator::Progress::kDone) continue;
    done = false;
    if (step == SdoConfigurator::Progress::kTimedOut) break;
  }
  if (!done || master_.state() != MasterState::kConfiguring) return;
  master_.send(nmt_frame(NmtCommand::kStart, 0));
  for (int i = 0; i < n; ++i) {
    consumers_[i].restart(now);
    drives_[i].begin_enable();
  }
  master_.enter(MasterState::kEnabling);
}

void DriveMaster::process_sync(std::uint64_t now) {
  // A drive that sent nothing since the last SYNC missed a TPDO.
  if (master_.state() != MasterState::kFault && master_.counters().syncs > 1) {
    for (int i = 0; i < config_.drives; ++i) {
      if (drives_[i].miss_tpdo(config_.max_missed_tpdos))
        master_.raise(FaultCause::kMissedTpdo, i, static_cast<std::uint32_t>(drives_[i].status().missed_tpdos));
    }
  }
  if (master_.state() == MasterState::kEnabling)
    process_enabling(now);
  else if (master_.state() == MasterState::kOperational)
    process_operational();
  // A reset waits until no drive is still in its fault reaction (slowing down on its quick-stop
  // ramp): a drive reset mid-reaction would only fault again at standstill, after the enabling.
  if (master_.state() == MasterState::kFault && pending_reset_ && !any_fault_reaction()) process_reset(now);
  if (master_.state() != MasterState::kBooting) sync_.send(master_);  // (a re-bring-up has just begun)
}

void DriveMaster::process_enabling(std::uint64_t now) {
  const int n = config_.drives;
  bool all_known = true;
  for (int i = 0; i < n; ++i) all_known = all_known && drives_[i].status().position_known;
  bool all_enabled = all_known;
  if (all_known) {
    for (int i = 0; i < n; ++i) all_enabled = drives_[i].enable_step(master_) && all_enabled;
    send_targets();
    if (all_enabled) master_.enter(MasterState::kOperational);
  }
  if (!all_enabled && now - master_.state_since() > config_.enable_timeout_us) {
    int slow = 0;
    while (slow < n && drives_[slow].status().state == DriveState::kOperationEnabled) ++slow;
    master_.raise(FaultCause::kEnableTimeout, slow < n ? slow : -1, 0);
  }
}

void DriveMaster::process_operational() {
  for (int i = 0; i < config_.drives; ++i) drives_[i].check_following(i, master_);
  if (master_.state() == MasterState::kOperational) send_targets();
}

bool DriveMaster::any_fault_reaction() const {
  for (int i = 0; i < config_.drives; ++i)
    if (drives_[i].status().state == DriveState::kFaultReactionActive) return true;
  return false;
}

void DriveMaster::process_reset(std::uint64_t now) {
  pending_reset_ = false;
  (void)master_.take_quick_stop();  // the reset replaces the stop asked for by the fault
  if (reconfigure_) {
    // A rebooted drive is never enabled on its factory objects: everything again from NMT reset.
    // A faulted drive's fault is reset first, while its RPDO2 is still configured (NMT reset
    // communication keeps the CiA 402 state, and a drive in fault never enables).
    reconfigure_ = false;
    for (int i = 0; i < config_.drives; ++i)
      if (drives_[i].status().state == DriveState::kFault)
        drives_[i].send_controlword(master_, controlword::kFaultReset);
    master_.clear_fault();
    begin_bring_up(now);
    return;
  }
  for (int i = 0; i < config_.drives; ++i) {
    drives_[i].reset_fault(master_);
    consumers_[i].restart(now);
  }
  master_.clear_fault();
  master_.enter(MasterState::kEnabling);
}

}  // namespace cdpr::bus
