#include "cdpr/bus/cia402_drive.hpp"

namespace cdpr::bus {

void Cia402Drive::configure(const DriveConfig& config, bool packed, std::uint32_t sync_period_us) {
  winch_ = config.winch;
  node_ = static_cast<std::uint8_t>(config.winch.params.node_id);
  packed_ = packed;
  following_window_ = following_window_counts(config, sync_period_us);
  status_ = DriveStatus{};
}

bool Cia402Drive::on_tpdo(const PdoMapping& m, const std::uint32_t* values, bool on_sync) {
  DriveStatus& d = status_;
  for (int k = 0; k < m.count; ++k) {
    if (m.entries[k].index == object::kStatusword) d.statusword = static_cast<std::uint16_t>(values[k]);
    if (m.entries[k].index == object::kPositionActual) d.actual_counts = static_cast<std::int32_t>(values[k]);
    if (m.entries[k].index == object::kTorqueActual) d.torque_permille = static_cast<std::int16_t>(values[k]);
  }
  if (on_sync) {
    // Packed: the position counts once a statusword (TPDO2) has been seen since the enable began.
    d.position_known = packed_ ? d.statusword_known : true;
    d.missed_tpdos = 0;
  } else {
    d.statusword_known = true;
  }
  d.state = decode_statusword(d.statusword);
  return d.state == DriveState::kFault || d.state == DriveState::kFaultReactionActive;
}

bool Cia402Drive::enable_step(MasterContext& master) {
  if (status_.state == DriveState::kOperationEnabled) return true;
  status_.target_counts = status_.actual_counts;  // no jump on enable
  send_controlword(master, controlword_towards_enabled(status_.state));
  return false;
}

void Cia402Drive::check_following(int drive, MasterContext& master) const {
  // In 64 bits: a drive may report any int32 position (found by the fuzzer).
  const std::int64_t err = static_cast<std::int64_t>(status_.target_counts) - status_.actual_counts;
  const std::int64_t magnitude = err < 0 ? -err : err;
  if (magnitude > following_window_)
    master.raise(FaultCause::kFollowingError, drive,
                 static_cast<std::uint32_t>(magnitude > 0xFFFFFFFFll ? 0xFFFFFFFFll : magnitude));
}

void Cia402Drive::reset_fault(MasterContext& master) {
  const bool faulted = status_.state == DriveState::kFault;
  send_controlword(master, faulted ? controlword::kFaultReset : controlword::kDisableVoltage);
  begin_enable();
}

void Cia402Drive::send_controlword(MasterContext& master, std::uint16_t cw) {
  std::uint8_t b[2];
  put_u16(b, cw);
  controlword_ = cw;
  master.send(make_frame(kRpdo2Base + node_, b, 2));
}

}  // namespace cdpr::bus
