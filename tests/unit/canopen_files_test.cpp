// CiA 306 files and the virtual drive's object dictionary: the EDS is the drive's table, the
// drive's SDO server keeps to it (CiA 301 abort codes), every write of the master's bring-up is one
// the drive takes, the DCF carries the master's values, and a vendor EDS that lacks an object or a
// mapping the master needs is refused, naming the object.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/host/canopen/device_description.hpp"
#include "cdpr/host/canopen/drive_configuration.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/sim/virtual_drive.hpp"
#include "cdpr/host/sim/virtual_drive_objects.hpp"
#include "test_support.hpp"

namespace {

using namespace cdpr;
using namespace cdpr::host::canopen;

const bus::WinchLimits kLimits{1.5, 10.0};  // winch-controller's defaults

// One SDO exchange with a virtual drive.
bus::SdoResponse exchange(host::VirtualDrive& drive, const bus::SdoRequest& req, std::uint64_t& now,
                          std::uint8_t to = 1) {
  bus::FrameBuffer tx;
  const bus::CanFrame f = bus::sdo_request_frame(to, req);
  drive.process(now += 1000, &f, 1, tx);
  for (int k = 0; k < tx.count; ++k) {
    std::uint8_t node = 0;
    bus::SdoResponse r;
    if (bus::decode_sdo_response(tx.frames[k], node, r)) return r;
  }
  ADD_FAILURE() << "no SDO response";
  return {};
}

bus::SdoRequest upload(std::uint16_t index, std::uint8_t sub) {
  bus::SdoRequest r;
  r.write = false;
  r.index = index;
  r.subindex = sub;
  return r;
}

bus::SdoRequest download(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
  bus::SdoRequest r;
  r.index = index;
  r.subindex = sub;
  r.value = value;
  r.size = size;
  return r;
}

DeviceDescription builtin() {
  auto d = parse_device_description(virtual_drive_eds(), "virtual.eds");
  EXPECT_TRUE(d.ok()) << d.error().message;
  return d.ok() ? *d : DeviceDescription{};
}

std::vector<DriveConfiguration> unibo_configuration(bool packed) {
  const auto r = host::load_robot_file(cdpr::test::source_path("targets/robots/unibo-4cable.yaml"));
  EXPECT_TRUE(r.ok());
  if (!r.ok()) return {};
  auto c = master_configuration(master_config_for(r->robot, 500.0, packed, kLimits));
  EXPECT_TRUE(c.ok()) << c.error().message;
  return c.ok() ? *c : std::vector<DriveConfiguration>{};
}

TEST(VirtualDriveObjects, EveryEntryOfTheEdsIsServedWithItsSize) {
  host::VirtualDrive drive(host::VirtualDriveConfig{});
  std::uint64_t now = 0;
  int count = 0;
  const host::OdSubEntry* entries = host::virtual_drive_entries(count);
  const DeviceDescription eds = builtin();
  ASSERT_EQ(static_cast<int>(eds.entries.size()), count);
  for (int k = 0; k < count; ++k) {
    const host::OdSubEntry& e = entries[k];
    const OdEntry* in_eds = eds.find(e.index, e.subindex);
    ASSERT_NE(in_eds, nullptr) << std::hex << e.index << " sub " << int(e.subindex);
    EXPECT_EQ(in_eds->access, host::od_access_name(e.access));
    EXPECT_EQ(in_eds->pdo_mapping, e.pdo_mappable);
    const bus::SdoResponse r = exchange(drive, upload(e.index, e.subindex), now);
    EXPECT_FALSE(r.abort) << std::hex << e.index << " sub " << int(e.subindex) << " abort " << r.value;
    EXPECT_EQ(r.size, host::od_type_bytes(e.type)) << std::hex << e.index;
    if (!e.node_relative && e.index != 0x6041 && e.index != 0x6064) {
      EXPECT_EQ(r.value, e.default_value) << std::hex << e.index;
    }
  }
  EXPECT_EQ(exchange(drive, upload(0x1400, 1), now).value, 0x201u);  // $NODEID+0x200
}

TEST(VirtualDriveObjects, AbortCodesOfCiA301) {
  host::VirtualDrive drive(host::VirtualDriveConfig{});
  std::uint64_t now = 0;
  EXPECT_EQ(exchange(drive, upload(0x2000, 0), now).value, 0x06020000u);           // no object
  EXPECT_EQ(exchange(drive, upload(0x1016, 2), now).value, 0x06090011u);           // no sub-index
  EXPECT_EQ(exchange(drive, download(0x6041, 0, 1, 2), now).value, 0x06010002u);   // read only
  EXPECT_EQ(exchange(drive, download(0x1017, 0, 50, 4), now).value, 0x06070010u);  // wrong length
  EXPECT_EQ(exchange(drive, download(0x6060, 0, 1, 1), now).value, 0x06090030u);   // CSP only
  // A TPDO mapping of a non-mappable object, and of one beyond 64 bits, refused when the count is set.
  EXPECT_FALSE(exchange(drive, download(0x1A01, 0, 0, 1), now).abort);
  EXPECT_FALSE(exchange(drive, download(0x1A01, 1, 0x10170010u, 4), now).abort);
  EXPECT_EQ(exchange(drive, download(0x1A01, 0, 1, 1), now).value, 0x06040041u);
  for (std::uint8_t s = 1; s <= 3; ++s) EXPECT_FALSE(exchange(drive, download(0x1A01, s, 0x60640020u, 4), now).abort);
  EXPECT_EQ(exchange(drive, download(0x1A01, 0, 3, 1), now).value, 0x06040042u);
  // An RPDO may not map a read-only object.
  EXPECT_FALSE(exchange(drive, download(0x1601, 0, 0, 1), now).abort);
  EXPECT_FALSE(exchange(drive, download(0x1601, 1, 0x60410010u, 4), now).abort);
  EXPECT_EQ(exchange(drive, download(0x1601, 0, 1, 1), now).value, 0x06040041u);
  // 0x6061 shows the mode.
  EXPECT_EQ(exchange(drive, upload(0x6061, 0), now).value, 8u);
}

TEST(MasterConfiguration, EveryWriteIsOneTheVirtualDriveTakes) {
  for (bool packed : {false, true}) {
    const std::vector<DriveConfiguration> configs = unibo_configuration(packed);
    ASSERT_EQ(configs.size(), 4u);
    for (const DriveConfiguration& c : configs) {
      host::VirtualDriveConfig vc;
      vc.node = c.node;
      host::VirtualDrive drive(vc);
      std::uint64_t now = 0;
      bool mode = false, consumer = false, producer = false, option = false, period = false;
      for (const SdoWrite& w : c.writes) {
        const bus::SdoResponse r = exchange(drive, download(w.index, w.subindex, w.value, w.size), now, c.node);
        EXPECT_FALSE(r.abort) << std::hex << w.index << " sub " << int(w.subindex) << " abort 0x" << r.value;
        mode = mode || (w.index == 0x6060 && w.value == 8);
        consumer = consumer || (w.index == 0x1016 && w.subindex == 1 && w.value == ((0x7Fu << 16) | 200u));
        producer = producer || (w.index == 0x1017 && w.value == 50);
        option = option || (w.index == 0x6007 && w.value == 1);
        period = period || (w.index == 0x60C2 && w.subindex == 1 && w.value == 20);  // 2 ms = 20 x 100 us
      }
      EXPECT_TRUE(mode && consumer && producer && option && period)
          << "node " << int(c.node) << mode << consumer << producer << option << period;
    }
  }
}

TEST(Dcf, CarriesTheMastersLastValues) {
  const std::vector<DriveConfiguration> configs = unibo_configuration(false);
  ASSERT_FALSE(configs.empty());
  const std::string text = drive_dcf(builtin(), configs[1], "x.dcf", "cable 2", "unibo", 1000);
  auto dcf = parse_device_description(text, "x.dcf");
  ASSERT_TRUE(dcf.ok()) << dcf.error().message;
  auto value = [&](std::uint16_t i, std::uint8_t s) {
    const OdEntry* e = dcf->find(i, s);
    return e && e->parameter_value ? *e->parameter_value : std::string("none");
  };
  EXPECT_EQ(value(0x6060, 0), "8");
  EXPECT_EQ(value(0x1017, 0), "0x0032");
  EXPECT_EQ(value(0x1016, 1), "0x007F00C8");
  EXPECT_EQ(value(0x1800, 1), "0x00000182");  // valid (the last write), not the disabled one
  EXPECT_EQ(value(0x60C2, 2), "-4");
  EXPECT_EQ(value(0x1A00, 0), "0x02");
  EXPECT_EQ(value(0x1001, 0), "none");  // never written
  EXPECT_NE(text.find("NodeID=2\n"), std::string::npos);
  EXPECT_NE(text.find("Baudrate=1000\n"), std::string::npos);
}

// The virtual drive's EDS with one change, as a vendor file that lacks something.
DeviceDescription edited(const std::string& from, const std::string& to) {
  std::string text = virtual_drive_eds();
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  auto d = parse_device_description(text, "vendor.eds");
  EXPECT_TRUE(d.ok()) << d.error().message;
  return d.ok() ? *d : DeviceDescription{};
}

TEST(VendorEds, TheVirtualDrivesOwnIsAccepted) {
  for (const DriveConfiguration& c : unibo_configuration(true))
    EXPECT_FALSE(check_drive(builtin(), c, "drive").status != Status::kOk);
}

TEST(VendorEds, ALackingObjectOrMappingIsRefusedByName) {
  const DriveConfiguration c = unibo_configuration(false)[0];
  struct Case {
    const char* from;
    const char* to;
    const char* says;
  } cases[] = {
      {"[60C2sub1]", "[60C2sub9]", "0x60C2 sub 1 (Interpolation time period: Interpolation time period value)"},
      {"[6007]\nParameterName=Abort connection option code\nObjectType=0x7\nDataType=0x0003\nAccessType=rw",
       "[6007]\nParameterName=Abort connection option code\nObjectType=0x7\nDataType=0x0003\nAccessType=ro",
       "0x6007 sub 0 (Abort connection option code) is ro"},
      {"[607A]\nParameterName=Target "
       "position\nObjectType=0x7\nDataType=0x0004\nAccessType=rw\nDefaultValue=0\nPDOMapping=1",
       "[607A]\nParameterName=Target "
       "position\nObjectType=0x7\nDataType=0x0004\nAccessType=rw\nDefaultValue=0\nPDOMapping=0",
       "0x607A sub 0 (Target position) cannot be mapped into a PDO"},
      {"[1017]\nParameterName=Producer heartbeat time\nObjectType=0x7\nDataType=0x0006",
       "[1017]\nParameterName=Producer heartbeat time\nObjectType=0x7\nDataType=0x0007", "0x1017 sub 0"},
  };
  for (const Case& k : cases) {
    const host::Error e = check_drive(edited(k.from, k.to), c, "the drive of cable 1");
    EXPECT_EQ(e.status, Status::kInvalidRobot) << k.says;
    EXPECT_NE(e.message.find(k.says), std::string::npos) << e.message;
    EXPECT_NE(e.message.find("the drive of cable 1 (node 1): vendor.eds"), std::string::npos) << e.message;
  }
}

TEST(VendorEds, NamedInTheRobotFileAndCheckedBeforeBringUp) {
  const std::string dir = ::testing::TempDir();
  std::string eds = virtual_drive_eds();
  eds.replace(eds.find("[6060]"), 6, "[6F60]");  // no modes of operation
  ASSERT_FALSE(write_file_atomically(dir + "/lacking.eds", eds));
  std::ifstream in(cdpr::test::source_path("targets/robots/unibo-2cable.yaml"));
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t winch = yaml.find("winch: {node_id: 3");
  ASSERT_NE(winch, std::string::npos);
  yaml.insert(winch + 8, "eds: lacking.eds, ");
  const auto r = host::parse_robot_yaml(yaml, dir + "/robot.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->winch_eds.size(), 2u);
  EXPECT_EQ(r->winch_eds[0], "");
  EXPECT_EQ(r->winch_eds[1], dir + "/lacking.eds");
  const host::Error e = check_drives_before_bring_up(*r, master_config_for(r->robot, 500.0, false, kLimits));
  EXPECT_NE(e.message.find("the drive of cable 3 (node 3): " + dir +
                           "/lacking.eds: has no 0x6060 sub 0 (Modes of operation)"),
            std::string::npos)
      << e.message;
}

TEST(DeviceDescription, RefusesWhatIsNotAnEds) {
  EXPECT_FALSE(parse_device_description("[1000]\nParameterName=x\nDataType=0x0007\n", "a.eds").ok());  // no AccessType
  EXPECT_FALSE(parse_device_description("[1000]\nAccessType=rw\nAccessType=ro\nDataType=7\n", "a.eds").ok());
  EXPECT_FALSE(parse_device_description("[1000sub1]\nAccessType=rw\nDataType=7\n", "a.eds").ok());  // no [1000]
  EXPECT_FALSE(parse_device_description("this is not ini\n", "a.eds").ok());
  auto compact = parse_device_description(
      "[1016]\nParameterName=c\nObjectType=0x8\nDataType=0x0007\nAccessType=rw\nCompactSubObj=3\n", "a.eds");
  ASSERT_TRUE(compact.ok()) << compact.error().message;
  EXPECT_NE(compact->find(0x1016, 3), nullptr);
  EXPECT_EQ(compact->find(0x1016, 4), nullptr);
}

// The DCF's configuration is the programs' own (control::make_controller_config): the same period
// at any rate (600 Hz: 1667 us, rounded) and the same winch limits, so the quick-stop ramp 0x6085
// in the DCF is the one winch-controller writes.
TEST(CanopenFiles, TheMasterConfigurationIsTheProgramsOwn) {
  auto r = host::load_robot_file(cdpr::test::source_path("targets/robots/unibo-4cable.yaml"));
  ASSERT_TRUE(r) << r.error().message;
  for (double rate : {500.0, 600.0, 1000.0}) {
    const bus::MasterConfig dcf = master_config_for(r->robot, rate, false, kLimits);
    const bus::MasterConfig programs = control::make_controller_config(r->robot, rate, kLimits).master;
    EXPECT_EQ(dcf.sync_period_us, programs.sync_period_us) << rate;
    EXPECT_EQ(dcf.sync_period_us, control::control_period_us(rate)) << rate;
    for (int i = 0; i < r->robot.n; ++i) {
      EXPECT_EQ(dcf.drive[i].winch.limits.max_accel, programs.drive[i].winch.limits.max_accel) << i;
      EXPECT_EQ(dcf.drive[i].winch.limits.max_speed, programs.drive[i].winch.limits.max_speed) << i;
    }
  }
  EXPECT_EQ(master_config_for(r->robot, 600.0, false, kLimits).sync_period_us, 1667u);
}

}  // namespace
