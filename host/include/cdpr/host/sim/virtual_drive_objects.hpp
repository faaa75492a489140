// The object dictionary of the virtual CiA 402 drive: every object its SDO server answers for,
// with CiA 301 data types, access, defaults and whether it may be mapped into a PDO. One table for
// the SDO server (access checks, the size of an upload, defaults) and for the drive's EDS
// (host/canopen writes it from this table: the EDS cannot list an object the drive lacks).
// Constant data only: the drive's cycle reads it, never allocates.
#pragma once

#include <cstdint>

namespace cdpr::host {

// CiA 301 data types (their EDS DataType codes).
enum class OdType : std::uint16_t {
  kInteger8 = 0x0002,
  kInteger16 = 0x0003,
  kInteger32 = 0x0004,
  kUnsigned8 = 0x0005,
  kUnsigned16 = 0x0006,
  kUnsigned32 = 0x0007,
};
int od_type_bytes(OdType t);
bool od_type_signed(OdType t);

enum class OdAccess : std::uint8_t { kRo, kRw, kConst };
const char* od_access_name(OdAccess a);  // EDS AccessType: "ro", "rw", "const"

// CiA 306 ObjectType: a simple variable, an array (sub-entries of one type) or a record.
enum class OdObjectType : std::uint8_t { kVar = 7, kArray = 8, kRecord = 9 };

struct OdObject {
  std::uint16_t index;
  OdObjectType type;
  const char* name;
};

struct OdSubEntry {
  std::uint16_t index;
  std::uint8_t subindex;  // 0 for a VAR
  const char* name;
  OdType type;
  OdAccess access;
  std::uint32_t default_value;  // the bit pattern (two's complement for signed types)
  bool node_relative;           // the default is $NODEID + default_value (PDO COB-IDs)
  bool pdo_mappable;
};

// The drive's objects and their sub-entries, each ordered by index (and subindex).
const OdObject* virtual_drive_objects(int& count);
const OdSubEntry* virtual_drive_entries(int& count);
const OdObject* virtual_drive_object(std::uint16_t index);
const OdSubEntry* virtual_drive_entry(std::uint16_t index, std::uint8_t subindex);
// The number of RPDOs and TPDOs it has (0x1400.., 0x1800..), and mapping entries per PDO.
inline constexpr int kVirtualDrivePdos = 2;
inline constexpr int kVirtualDriveMapEntries = 8;
// CiA 301 dummy entries the drive accepts in RPDO mappings (0x0002..0x0007: the integer and
// unsigned types above).
bool virtual_drive_dummy(std::uint16_t index);
// 0x1000: CiA 402 (0x0192), servo drive (additional information 0x0002).
inline constexpr std::uint32_t kVirtualDriveDeviceType = 0x00020192u;

}  // namespace cdpr::host
