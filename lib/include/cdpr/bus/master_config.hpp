// What the cyclic master is configured with, and what it configures in each drive: the PDO layout
// (plain or packed, bus_load.hpp) and the list of SDO writes of the bring-up (CiA 301/402 objects).
// Free of the master itself, so that a tool can print the same configuration (a DCF) without one.
#pragma once

#include <cstdint>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/sdo_configurator.hpp"
#include "cdpr/bus/winch_map.hpp"
#include "cdpr/status.hpp"

namespace cdpr::bus {

inline constexpr int kMaxDrives = 8;

struct DriveConfig {
  WinchMap winch;  // its window: bus::following_window(params, limits, SYNC period), in counts through the map
};

struct MasterConfig {
  int drives = 0;
  DriveConfig drive[kMaxDrives];
  std::uint32_t sync_period_us = 1000;
  std::uint16_t heartbeat_period_ms = 50;  // drive producer period
  std::uint8_t master_node_id = 0x7F;      // the master's heartbeat COB-ID is 0x700 + this
  std::uint16_t master_heartbeat_ms = 50;  // the master's own heartbeat period
  // Each drive's consumer time for the master's heartbeat (0x1016): silent this long, the drive
  // faults (0x6007 = 1, its fault reaction stops the motor). 0: not configured (not recommended).
  std::uint16_t drive_consumer_ms = 200;
  std::uint32_t heartbeat_timeout_us = 200000;
  std::uint32_t boot_timeout_us = 2000000;
  // Configuration SDOs are not real time: a vendor drive (or python-canopen's SdoServer in a VM)
  // may take well over 100 ms to answer; CANopenNode's examples wait 1 s, python-canopen 0.3 s.
  std::uint32_t sdo_timeout_us = 500000;
  std::uint32_t enable_timeout_us = 1000000;
  int max_missed_tpdos = 3;  // consecutive SYNCs without a TPDO from a drive
  // The bus-load remedy (bus_load.hpp "packed"): two drives' 4-byte targets share one 8-byte RPDO
  // (each maps its half, the other half as dummy 0x0007), and lean TPDOs: position only on SYNC
  // (TPDO1, 4 bytes), statusword on change (TPDO2).
  bool packed = false;
  // The drives' torque actual (0x6077, per mille of 0x6076) in TPDO1 at every SYNC, 2 bytes more per
  // drive and cycle: what a calibration by the winches measures (issue 21).
  bool torque = false;
};

inline constexpr std::uint16_t kDummyUnsigned32 = 0x0007;  // CiA 301 dummy mapping entry

// kInvalidArgument for a configuration the master cannot run: drive count, SYNC period, node ids
// (1..127, distinct, not the master's), heartbeat times, a following window under one count, a
// quick-stop ramp outside 1..2^32-1 counts/s², a quick stop option or fault reaction not supported
// (WinchParams: 0x605A in {0, 2, 6}, 0x605E in {0, 2}).
Status check_master_config(const MasterConfig& config);

// Drive i's quick-stop deceleration 0x6085 in counts/s² (its winch's acceleration limit), rounded.
double quick_stop_deceleration_counts(const DriveConfig& drive);

// The following-error window of drive i in counts (bus::following_window at the SYNC period, through its map).
std::int64_t following_window_counts(const DriveConfig& drive, std::uint32_t sync_period_us);

// The drives' TPDO1 (on SYNC) and TPDO2 (packed: statusword on change), as the master decodes them.
PdoMapping tpdo1_mapping(const MasterConfig& config);
PdoMapping tpdo2_mapping();
// Drive i's RPDO1 as the drive maps it, and the target frame led by drive i as the master packs it.
PdoMapping rpdo1_mapping(const MasterConfig& config, int i);
PdoMapping target_frame_mapping(const MasterConfig& config, int i);
// The COB-ID of drive i's RPDO1 (packed: drives 2k and 2k+1 share drive 2k's).
std::uint32_t rpdo1_cob_id(const MasterConfig& config, int i);

// Drive i's bring-up writes, in order: CSP mode, the interpolation period (= the SYNC period), the
// PDOs (the CiA 301 way: disabled, mapping cleared, entries, count, transmission type, enabled), the
// consumer of the master's heartbeat with "fault" on its loss, the quick-stop ramp (0x6085), the
// quick stop option (0x605A) and the fault reaction (0x605E), the heartbeat producer.
// kCapacityExceeded when they do not fit the configurator.
Status build_drive_configuration(const MasterConfig& config, int i, SdoConfigurator& out);

}  // namespace cdpr::bus
