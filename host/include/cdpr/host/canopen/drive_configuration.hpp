// What the master configures in each drive at bring-up, as CANopen files: the writes come from
// bus::DriveMaster itself (its bring-up run against an SDO server that acknowledges every write: one
// source of truth, no second list), checked against the drive's EDS (a vendor's, named in the robot
// file as winch.eds, or the virtual drive's) and written as a CiA 306 DCF per drive.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cdpr/bus/drive_master.hpp"
#include "cdpr/host/canopen/device_description.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/error.hpp"

namespace cdpr::host::canopen {

struct SdoWrite {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t value = 0;
  std::uint8_t size = 4;  // bytes
};

struct DriveConfiguration {
  int drive = 0;  // index into MasterConfig::drive (= the cable's index)
  std::uint8_t node = 0;
  std::vector<SdoWrite> writes;  // in the master's order (a PDO's COB-ID twice: disabled, then valid)
};

// The master's configuration for a robot, as winch-controller sets it: control::make_controller_config
// (its defaults for the heartbeats and timeouts; the SYNC period of `rate_hz`; the winch `limits`,
// which give the quick-stop ramp 0x6085), `packed` as --packed.
bus::MasterConfig master_config_for(const Robot& robot, double rate_hz, bool packed, const bus::WinchLimits& limits);

// Runs the master's bring-up (NMT reset, boot-ups, every SDO write acknowledged) up to its NMT start
// and returns, per drive, the writes it made. An error when the master refuses the configuration
// or does not reach NMT start.
Result<std::vector<DriveConfiguration>> master_configuration(const bus::MasterConfig& config);

// The EDS of the simulated drive (host/sim/virtual_drive_objects.hpp), and the same parsed.
std::string virtual_drive_eds();
inline constexpr const char* kVirtualDriveEdsName = "cdpr-virtual-drive.eds";

// Whether a drive described by `eds` can take this configuration: every object the master writes
// exists, is writable and has the write's size; every object mapped into a PDO exists and may be
// mapped (or is a dummy the device supports). The error names the drive (`who`), the object and why.
Error check_drive(const DeviceDescription& eds, const DriveConfiguration& c, const std::string& who);

// The DCF: the EDS with ParameterValue set to the last value the master writes to each entry, and
// [DeviceComissioning] (node id, bit rate in kbit/s, names).
std::string drive_dcf(DeviceDescription eds, const DriveConfiguration& c, const std::string& file_name,
                      const std::string& node_name, const std::string& network_name, std::uint32_t bitrate_kbit);

// Per drive of a loaded robot file, its EDS: the one its winch names (winch.eds), else the
// virtual drive's. Then check_drive() for each: the first drive that lacks something is the error.
struct DriveDescriptions {
  std::vector<DeviceDescription> eds;  // per drive
  std::vector<std::string> eds_file;   // the vendor file, or "" for the virtual drive's
};
Result<DriveDescriptions> check_robot_drives(const RobotFile& robot, const std::vector<DriveConfiguration>& configs);

// What a program runs before bring-up: the master's configuration checked against every drive's
// EDS (vendor or virtual). An error names the drive, the EDS file and the object.
Error check_drives_before_bring_up(const RobotFile& robot, const bus::MasterConfig& config);

}  // namespace cdpr::host::canopen
