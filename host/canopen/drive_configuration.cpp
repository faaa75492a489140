#include "cdpr/host/canopen/drive_configuration.hpp"

#include "cdpr/control/winch_controller.hpp"

#include <strings.h>

#include <fmt/format.h>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/host/sim/virtual_drive_objects.hpp"

namespace cdpr::host::canopen {

namespace {

bool signed_type(std::uint16_t data_type) {
  return data_type == 0x0002 || data_type == 0x0003 || data_type == 0x0004;
}

// A value as CiA 306 writes it: signed types in decimal, the others in hex.
std::string value_text(std::uint32_t value, std::uint16_t data_type, int bytes) {
  if (signed_type(data_type)) {
    const int shift = 32 - 8 * bytes;
    const std::int32_t v = static_cast<std::int32_t>(value << shift) >> shift;  // sign-extended
    return std::to_string(v);
  }
  return fmt::format("0x{:0{}X}", value, 2 * bytes);
}

// The name the virtual drive's table gives an object (the master writes only objects it has).
std::string known_name(std::uint16_t index, std::uint8_t sub) {
  const OdSubEntry* e = virtual_drive_entry(index, sub);
  const OdObject* o = virtual_drive_object(index);
  if (o == nullptr) return "";
  if (o->type == OdObjectType::kVar || e == nullptr) return o->name;
  return std::string(o->name) + ": " + e->name;
}

std::string object_text(std::uint16_t index, std::uint8_t sub) {
  const std::string name = known_name(index, sub);
  return fmt::format("0x{:04X} sub {}{}", index, sub, name.empty() ? "" : " (" + name + ")");
}

bool mapping_object(std::uint16_t index) {
  return (index >= 0x1600 && index <= 0x17FF) || (index >= 0x1A00 && index <= 0x1BFF);
}

std::string default_text(const OdSubEntry& e) {
  if (e.node_relative) return fmt::format("$NODEID+0x{:X}", e.default_value);
  return value_text(e.default_value, static_cast<std::uint16_t>(e.type), od_type_bytes(e.type));
}

void add_object_sections(std::string& out, const OdObject& o) {
  int count = 0;
  const OdSubEntry* entries = virtual_drive_entries(count);
  int subs = 0;
  for (int k = 0; k < count; ++k) subs += entries[k].index == o.index ? 1 : 0;
  out += fmt::format("\n[{:04X}]\nParameterName={}\nObjectType=0x{:X}\n", o.index, o.name, static_cast<int>(o.type));
  if (o.type != OdObjectType::kVar) out += fmt::format("SubNumber={}\n", subs);
  for (int k = 0; k < count; ++k) {
    const OdSubEntry& e = entries[k];
    if (e.index != o.index) continue;
    if (o.type != OdObjectType::kVar)
      out += fmt::format("\n[{:04X}sub{:X}]\nParameterName={}\nObjectType=0x7\n", e.index, e.subindex, e.name);
    out += fmt::format("DataType=0x{:04X}\nAccessType={}\nDefaultValue={}\nPDOMapping={}\n", static_cast<int>(e.type),
                       od_access_name(e.access), default_text(e), e.pdo_mappable ? 1 : 0);
  }
}

void add_object_list(std::string& out, const char* section, bool (*belongs)(std::uint16_t)) {
  int count = 0;
  const OdObject* objects = virtual_drive_objects(count);
  std::vector<std::uint16_t> list;
  for (int k = 0; k < count; ++k)
    if (belongs(objects[k].index)) list.push_back(objects[k].index);
  out += fmt::format("\n[{}]\nSupportedObjects={}\n", section, list.size());
  for (std::size_t k = 0; k < list.size(); ++k) out += fmt::format("{}=0x{:04X}\n", k + 1, list[k]);
  for (int k = 0; k < count; ++k)
    if (belongs(objects[k].index)) add_object_sections(out, objects[k]);
}

bool has_section(const DeviceDescription& d, const std::string& name) {
  for (const IniSection& s : d.sections)
    if (s.name.size() == name.size() && strncasecmp(s.name.c_str(), name.c_str(), name.size()) == 0) return true;
  return false;
}

bool mandatory(std::uint16_t i) {
  return i == 0x1000 || i == 0x1001 || i == 0x1018;
}
bool optional(std::uint16_t i) {
  return !mandatory(i) && (i < 0x2000 || i >= 0x6000);
}
bool manufacturer(std::uint16_t i) {
  return i >= 0x2000 && i < 0x6000;
}

}  // namespace

bus::MasterConfig master_config_for(const Robot& robot, double rate_hz, bool packed, const bus::WinchLimits& limits) {
  // The programs' one configuration: the same period (rounded, not truncated) and the same limits,
  // so the DCF holds what winch-controller writes (a DCF with its own defaults had 0x6085 at half).
  bus::MasterConfig config = control::make_controller_config(robot, rate_hz, limits).master;
  config.packed = packed;
  return config;
}

Result<std::vector<DriveConfiguration>> master_configuration(const bus::MasterConfig& config) {
  bus::DriveMaster master;
  if (master.init(config) != Status::kOk)
    return make_error(Status::kInvalidArgument,
                      "the master refuses this drive configuration (node ids 1..127, distinct)");
  std::vector<DriveConfiguration> out(static_cast<std::size_t>(config.drives));
  for (int i = 0; i < config.drives; ++i) {
    out[static_cast<std::size_t>(i)].drive = i;
    out[static_cast<std::size_t>(i)].node = static_cast<std::uint8_t>(config.drive[i].winch.params.node_id);
  }
  (void)master.start();
  bus::FrameBuffer tx, rx;
  std::uint64_t now = 1000;
  // Bounded: a bring-up is a few hundred SDO round trips; 10^5 cycles is far beyond it.
  for (int cycle = 0; cycle < 100000; ++cycle, now += 1000) {
    tx.clear();
    (void)master.process(now, rx.frames, rx.count, tx);
    rx.clear();
    for (int k = 0; k < tx.count; ++k) {
      const bus::CanFrame& f = tx.frames[k];
      bus::NmtCommand cmd;
      std::uint8_t node = 0;
      bus::SdoRequest req;
      if (bus::decode_nmt(f, cmd, node)) {
        if (cmd == bus::NmtCommand::kStart) return out;
        if (cmd == bus::NmtCommand::kResetCommunication)
          for (const DriveConfiguration& c : out) rx.push(bus::heartbeat_frame(c.node, bus::NmtState::kBootUp));
      } else if (bus::decode_sdo_request(f, node, req) && req.write) {
        for (DriveConfiguration& c : out)
          if (c.node == node) c.writes.push_back(SdoWrite{req.index, req.subindex, req.value, req.size});
        bus::SdoResponse ack;
        ack.index = req.index;
        ack.subindex = req.subindex;
        rx.push(bus::sdo_response_frame(node, ack));
      } else if (bus::decode_sdo_request(f, node, req)) {
        // An upload (the rated torque with --torque): what the master reads is no configuration
        // (not in the DCF); answered "no such object", which the master takes as unknown.
        bus::SdoResponse none;
        none.abort = true;
        none.write = false;
        none.index = req.index;
        none.subindex = req.subindex;
        none.value = bus::kSdoAbortNoObject;
        rx.push(bus::sdo_response_frame(node, none));
      }
    }
    if (master.state() == bus::MasterState::kFault)
      return make_error(Status::kFault,
                        std::string("the master's bring-up faulted: ") + bus::fault_cause_name(master.fault().cause));
  }
  return make_error(Status::kNoConvergence, "the master's bring-up did not reach NMT start");
}

std::string virtual_drive_eds() {
  std::string out =
      "[FileInfo]\nFileName=cdpr-virtual-drive.eds\nFileVersion=1\nFileRevision=0\nEDSVersion=4.0\n"
      "Description=The simulated CiA 402 winch drive of cdpr-uacdpr (host/sim/virtual_drive)\n"
      "CreationTime=12:00PM\nCreationDate=12-17-2026\nCreatedBy=cdpr-uacdpr\n"
      "ModificationTime=12:00PM\nModificationDate=12-17-2026\nModifiedBy=cdpr-uacdpr\n"
      "\n[DeviceInfo]\nVendorName=cdpr-uacdpr\nVendorNumber=0x00000000\nProductName=cdpr virtual CiA 402 drive\n"
      "ProductNumber=0x00000402\nRevisionNumber=0x00010000\nOrderCode=cdpr-virtual-drive\n"
      "BaudRate_10=0\nBaudRate_20=0\nBaudRate_50=0\nBaudRate_125=1\nBaudRate_250=1\nBaudRate_500=1\n"
      "BaudRate_800=0\nBaudRate_1000=1\nSimpleBootUpMaster=0\nSimpleBootUpSlave=1\nGranularity=8\n"
      "DynamicChannelsSupported=0\nGroupMessaging=0\n";
  out += fmt::format("NrOfRXPDO={}\nNrOfTXPDO={}\nLSS_Supported=0\n", kVirtualDrivePdos, kVirtualDrivePdos);
  out += "\n[DummyUsage]\n";
  for (std::uint16_t i = 1; i <= 7; ++i) out += fmt::format("Dummy{:04X}={}\n", i, virtual_drive_dummy(i) ? 1 : 0);
  out +=
      "\n[Comments]\nLines=2\nLine1=Generated from the drive's object table (virtual_drive_objects.cpp):\n"
      "Line2=exactly the objects its SDO server answers for. Cyclic synchronous position only.\n";
  add_object_list(out, "MandatoryObjects", mandatory);
  add_object_list(out, "OptionalObjects", optional);
  add_object_list(out, "ManufacturerObjects", manufacturer);
  return out;
}

Error check_drive(const DeviceDescription& eds, const DriveConfiguration& c, const std::string& who) {
  auto refuse = [&](const std::string& why) {
    return make_error(Status::kInvalidRobot, fmt::format("{} (node {}): {}: {}", who, c.node, eds.origin, why));
  };
  for (const SdoWrite& w : c.writes) {
    const OdEntry* e = eds.find(w.index, w.subindex);
    if (e == nullptr)
      return refuse(fmt::format("has no {}, which the master writes at bring-up", object_text(w.index, w.subindex)));
    if (!e->writable())
      return refuse(fmt::format("{} is {} (AccessType), the master writes it at bring-up",
                                object_text(w.index, w.subindex), e->access));
    if (e->bytes() != w.size)
      return refuse(fmt::format("{} has DataType 0x{:04X} ({} bytes), the master writes {} bytes",
                                object_text(w.index, w.subindex), e->data_type, e->bytes(), w.size));
    if (!mapping_object(w.index) || w.subindex == 0) continue;
    // A mapping entry: the object it maps must exist and be mappable.
    const std::uint16_t index = static_cast<std::uint16_t>(w.value >> 16);
    const std::uint8_t sub = static_cast<std::uint8_t>(w.value >> 8);
    const char* pdo = w.index < 0x1A00 ? "an RPDO" : "a TPDO";
    if (index >= 0x0001 && index <= 0x0007 && sub == 0) {
      if (!eds.dummy_supported(index))
        return refuse(fmt::format("does not support the dummy entry 0x{:04X} ([DummyUsage]) the master maps into {}",
                                  index, pdo));
      continue;
    }
    const OdEntry* mapped = eds.find(index, sub);
    if (mapped == nullptr)
      return refuse(fmt::format("has no {}, which the master maps into {} ({})", object_text(index, sub), pdo,
                                object_text(w.index, w.subindex)));
    if (!mapped->pdo_mapping)
      return refuse(fmt::format("{} cannot be mapped into a PDO (PDOMapping=0), the master maps it into {}",
                                object_text(index, sub), pdo));
  }
  return Error::ok();
}

std::string drive_dcf(DeviceDescription eds, const DriveConfiguration& c, const std::string& file_name,
                      const std::string& node_name, const std::string& network_name, std::uint32_t bitrate_kbit) {
  for (const SdoWrite& w : c.writes) {  // the last write of an entry is its configured value
    const OdEntry* e = eds.find(w.index, w.subindex);
    const std::uint16_t type = e != nullptr ? e->data_type : 0x0007;
    const std::string value = value_text(w.value, type, w.size);
    const std::string sub_section = fmt::format("{:04X}sub{:X}", w.index, w.subindex);
    if (has_section(eds, sub_section)) {
      set_key(eds, sub_section, "ParameterValue", value);
    } else if (w.subindex == 0) {
      set_key(eds, fmt::format("{:04X}", w.index), "ParameterValue", value);
    } else {  // a compact array (CompactSubObj): its values in [XXXXValue]
      const std::string values = fmt::format("{:04X}Value", w.index);
      set_key(eds, values, std::to_string(w.subindex), value);
      int n = 0;
      for (const IniSection& sec : eds.sections)
        if (sec.name == values) n = static_cast<int>(sec.keys.size()) - (sec.find("NrOfEntries") ? 1 : 0);
      set_key(eds, values, "NrOfEntries", std::to_string(n));
    }
  }
  set_key(eds, "FileInfo", "FileName", file_name);
  set_key(eds, "FileInfo", "LastEDS", eds.origin.substr(eds.origin.find_last_of('/') + 1));
  set_key(eds, "DeviceComissioning", "NodeID", std::to_string(c.node));
  set_key(eds, "DeviceComissioning", "NodeName", node_name);
  set_key(eds, "DeviceComissioning", "Baudrate", std::to_string(bitrate_kbit));
  set_key(eds, "DeviceComissioning", "NetNumber", "1");
  set_key(eds, "DeviceComissioning", "NetworkName", network_name);
  set_key(eds, "DeviceComissioning", "CANopenManager", "0");
  set_key(eds, "DeviceComissioning", "LSS_SerialNumber", "0");
  return device_description_text(eds);
}

Result<DriveDescriptions> check_robot_drives(const RobotFile& robot, const std::vector<DriveConfiguration>& configs) {
  Result<DeviceDescription> builtin = parse_device_description(virtual_drive_eds(), kVirtualDriveEdsName);
  if (!builtin) return builtin.error();
  DriveDescriptions out;
  for (const DriveConfiguration& c : configs) {
    const std::size_t i = static_cast<std::size_t>(c.drive);
    const std::string file = i < robot.winch_eds.size() ? robot.winch_eds[i] : "";
    Result<DeviceDescription> eds = file.empty() ? builtin : load_device_description(file);
    if (!eds) return eds.error();
    const std::string who = fmt::format("the drive of cable {}", robot.robot.cables[i].name);
    if (Error e = check_drive(*eds, c, who)) return e;
    out.eds.push_back(std::move(eds.value()));
    out.eds_file.push_back(file);
  }
  return out;
}

Error check_drives_before_bring_up(const RobotFile& robot, const bus::MasterConfig& config) {
  auto configs = master_configuration(config);
  if (!configs) return configs.error();
  auto checked = check_robot_drives(robot, *configs);
  return checked ? Error::ok() : checked.error();
}

}  // namespace cdpr::host::canopen
