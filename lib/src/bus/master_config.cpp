#include "cdpr/bus/master_config.hpp"

#include <cmath>
#include <initializer_list>

#include "cdpr/bus/cia402.hpp"

namespace cdpr::bus {

namespace {
PdoMapping mapping(std::initializer_list<PdoEntry> entries) {
  PdoMapping m;
  for (const PdoEntry& e : entries) m.entries[m.count++] = e;
  return m;
}
constexpr PdoEntry kTarget{object::kTargetPosition, 0, 32}, kDummy{kDummyUnsigned32, 0, 32};
constexpr PdoEntry kStatuswordEntry{object::kStatusword, 0, 16}, kPosition{object::kPositionActual, 0, 32},
    kTorque{object::kTorqueActual, 0, 16};
constexpr std::uint16_t kHeartbeatConsumer = 0x1016;
constexpr std::uint16_t kAbortConnectionOption = 0x6007;  // CiA 402: reaction to a lost master
constexpr std::uint32_t kAbortWithFault = 1;
constexpr std::uint16_t kQuickStopOption = 0x605A;      // CiA 402: what a quick stop does
constexpr std::uint16_t kFaultReactionOption = 0x605E;  // CiA 402: what a fault does
constexpr std::uint16_t kQuickStopDeceleration = 0x6085;

bool supported_quick_stop_option(int option) {
  return option == 0 || option == 2 || option == 6;
}
bool supported_fault_reaction(int option) {
  return option == 0 || option == 2;
}

double window_counts(const DriveConfig& drive, std::uint32_t sync_period_us) {
  return following_window(drive.winch.params, drive.winch.limits, sync_period_us * 1e-6) *
         std::fabs(drive.winch.counts_per_metre());
}

// One PDO, the CiA 301 way: COB-ID disabled (bit 31), mapping cleared, entries written, count set,
// transmission type, COB-ID enabled.
bool add_pdo(SdoConfigurator& out, std::uint16_t comm, std::uint16_t map, std::uint32_t cob, const PdoMapping& m,
             std::uint8_t type) {
  bool ok = out.add(comm, 1, 0x80000000u | cob, 4);
  ok = out.add(map, 0, 0, 1) && ok;
  for (int k = 0; k < m.count; ++k) ok = out.add(map, static_cast<std::uint8_t>(k + 1), m.mapping_word(k), 4) && ok;
  ok = out.add(map, 0, static_cast<std::uint32_t>(m.count), 1) && ok;
  ok = out.add(comm, 2, type, 1) && ok;
  return out.add(comm, 1, cob, 4) && ok;
}
}  // namespace

Status check_master_config(const MasterConfig& config) {
  if (config.drives < 1 || config.drives > kMaxDrives || config.sync_period_us < 100 || config.max_missed_tpdos < 1)
    return Status::kInvalidArgument;
  if (config.master_node_id < 1 || config.master_node_id > 127 || config.master_heartbeat_ms == 0 ||
      (config.drive_consumer_ms != 0 && config.drive_consumer_ms <= config.master_heartbeat_ms))
    return Status::kInvalidArgument;
  for (int i = 0; i < config.drives; ++i) {
    const int id = config.drive[i].winch.params.node_id;
    if (id < 1 || id > 127 || id == config.master_node_id) return Status::kInvalidArgument;
    const double window = window_counts(config.drive[i], config.sync_period_us);
    if (!(window >= 1.0) || !(window < 2147483647.0)) return Status::kInvalidArgument;  // at least a count
    const double ramp = quick_stop_deceleration_counts(config.drive[i]);
    if (!(ramp >= 1.0) || !(ramp < 4294967295.0)) return Status::kInvalidArgument;  // 0x6085 is UNSIGNED32
    if (!supported_quick_stop_option(config.drive[i].winch.params.quick_stop_option) ||
        !supported_fault_reaction(config.drive[i].winch.params.fault_reaction))
      return Status::kInvalidArgument;
    for (int j = 0; j < i; ++j)
      if (config.drive[j].winch.params.node_id == id) return Status::kInvalidArgument;
  }
  return Status::kOk;
}

std::int64_t following_window_counts(const DriveConfig& drive, std::uint32_t sync_period_us) {
  return static_cast<std::int64_t>(std::llround(window_counts(drive, sync_period_us)));
}

double quick_stop_deceleration_counts(const DriveConfig& drive) {
  return std::round(drive.winch.limits.max_accel * std::fabs(drive.winch.counts_per_metre()));
}

PdoMapping tpdo1_mapping(const MasterConfig& config) {
  if (config.torque)
    return config.packed ? mapping({kPosition, kTorque}) : mapping({kStatuswordEntry, kPosition, kTorque});
  return config.packed ? mapping({kPosition}) : mapping({kStatuswordEntry, kPosition});
}

PdoMapping tpdo2_mapping() {
  return mapping({kStatuswordEntry});
}

PdoMapping rpdo1_mapping(const MasterConfig& config, int i) {
  if (!config.packed) return mapping({kTarget});
  return i % 2 == 0 ? mapping({kTarget, kDummy}) : mapping({kDummy, kTarget});
}

PdoMapping target_frame_mapping(const MasterConfig& config, int i) {
  if (!config.packed) return mapping({kTarget});
  return i + 1 < config.drives ? mapping({kTarget, kTarget}) : mapping({kTarget, kDummy});
}

std::uint32_t rpdo1_cob_id(const MasterConfig& config, int i) {
  const int leader = config.packed ? i - (i % 2) : i;
  return kRpdo1Base + static_cast<std::uint32_t>(config.drive[leader].winch.params.node_id);
}

Status build_drive_configuration(const MasterConfig& config, int i, SdoConfigurator& out) {
  const std::uint8_t node = static_cast<std::uint8_t>(config.drive[i].winch.params.node_id);
  out.clear(node);
  bool ok = out.add(object::kModesOfOperation, 0, static_cast<std::uint8_t>(kModeCyclicSynchronousPosition), 1);
  // Interpolation period = SYNC period, as value × 10^index s (index −4: 100 µs units).
  ok = out.add(object::kInterpolationPeriod, 1, config.sync_period_us / 100, 1) && ok;
  ok = out.add(object::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-4), 1) && ok;
  // RPDO1: target position, taken at SYNC. Packed: drives 2k and 2k+1 share the COB-ID of drive 2k,
  // the first maps the low half, the second the high half, each with a dummy for the other.
  ok = add_pdo(out, object::kRpdo1Communication, object::kRpdo1Mapping, rpdo1_cob_id(config, i),
               rpdo1_mapping(config, i), 1) &&
       ok;
  // RPDO2: controlword, acted on at once.
  ok = add_pdo(out, object::kRpdo1Communication + 1, object::kRpdo1Mapping + 1, kRpdo2Base + node,
               mapping({{object::kControlword, 0, 16}}), 255) &&
       ok;
  // TPDO1 on every SYNC: statusword + position actual, or (lean) position only.
  ok = add_pdo(out, object::kTpdo1Communication, object::kTpdo1Mapping, kTpdo1Base + node, tpdo1_mapping(config), 1) &&
       ok;
  // TPDO2 (lean layout): statusword, sent by the drive when it changes.
  if (config.packed)
    ok = add_pdo(out, object::kTpdo1Communication + 1, object::kTpdo1Mapping + 1, kTpdo2Base + node, tpdo2_mapping(),
                 255) &&
         ok;
  // The master's heartbeat watched by the drive; its loss is a fault (the drive's fault reaction
  // stops the winch): the drives stop when the controller dies.
  if (config.drive_consumer_ms > 0) {
    ok = out.add(kHeartbeatConsumer, 1,
                 (static_cast<std::uint32_t>(config.master_node_id) << 16) | config.drive_consumer_ms, 4) &&
         ok;
    ok = out.add(kAbortConnectionOption, 0, kAbortWithFault, 2) && ok;
  }
  // The drive's own reactions (what it does when the master cannot act): the quick-stop ramp at the
  // winch's acceleration limit, then the quick stop option and the fault reaction of the robot file.
  const WinchParams& w = config.drive[i].winch.params;
  ok = out.add(kQuickStopDeceleration, 0, static_cast<std::uint32_t>(quick_stop_deceleration_counts(config.drive[i])),
               4) &&
       ok;
  ok = out.add(kQuickStopOption, 0, static_cast<std::uint16_t>(w.quick_stop_option), 2) && ok;
  ok = out.add(kFaultReactionOption, 0, static_cast<std::uint16_t>(w.fault_reaction), 2) && ok;
  ok = out.add(object::kHeartbeatProducer, 0, config.heartbeat_period_ms, 2) && ok;
  // With the torque mapped: what it is relative to (its per mille of 0x6076, in mN·m), read once.
  if (config.torque) ok = out.add_read(object::kRatedTorque, 0) && ok;
  return ok ? Status::kOk : Status::kCapacityExceeded;
}

}  // namespace cdpr::bus
