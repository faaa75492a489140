#include "cdpr/host/sim/virtual_drive_objects.hpp"

namespace cdpr::host {

namespace {
using T = OdType;
using A = OdAccess;
using O = OdObjectType;

constexpr OdObject kObjects[] = {
    {0x1000, O::kVar, "Device type"},
    {0x1001, O::kVar, "Error register"},
    {0x1005, O::kVar, "COB-ID SYNC message"},
    {0x1016, O::kArray, "Consumer heartbeat time"},
    {0x1017, O::kVar, "Producer heartbeat time"},
    {0x1018, O::kRecord, "Identity object"},
    {0x1400, O::kRecord, "RPDO1 communication parameter"},
    {0x1401, O::kRecord, "RPDO2 communication parameter"},
    {0x1600, O::kRecord, "RPDO1 mapping parameter"},
    {0x1601, O::kRecord, "RPDO2 mapping parameter"},
    {0x1800, O::kRecord, "TPDO1 communication parameter"},
    {0x1801, O::kRecord, "TPDO2 communication parameter"},
    {0x1A00, O::kRecord, "TPDO1 mapping parameter"},
    {0x1A01, O::kRecord, "TPDO2 mapping parameter"},
    {0x6007, O::kVar, "Abort connection option code"},
    {0x6040, O::kVar, "Controlword"},
    {0x6041, O::kVar, "Statusword"},
    {0x6060, O::kVar, "Modes of operation"},
    {0x6061, O::kVar, "Modes of operation display"},
    {0x605A, O::kVar, "Quick stop option code"},
    {0x605E, O::kVar, "Fault reaction option code"},
    {0x6064, O::kVar, "Position actual value"},
    {0x6065, O::kVar, "Following error window"},
    {0x6076, O::kVar, "Motor rated torque"},
    {0x6077, O::kVar, "Torque actual value"},
    {0x607A, O::kVar, "Target position"},
    {0x6085, O::kVar, "Quick stop deceleration"},
    {0x60C2, O::kRecord, "Interpolation time period"},
    {0x6502, O::kVar, "Supported drive modes"},
};

// A PDO mapping record: the count, then 8 entries (the first `n` defaulted to d1, d2).
#define CDPR_MAP(idx, n, d1, d2)                                                \
  {idx, 0, "Number of mapped objects", T::kUnsigned8, A::kRw, n, false, false}, \
      {idx, 1, "Mapped object 1", T::kUnsigned32, A::kRw, d1, false, false},    \
      {idx, 2, "Mapped object 2", T::kUnsigned32, A::kRw, d2, false, false},    \
      {idx, 3, "Mapped object 3", T::kUnsigned32, A::kRw, 0, false, false},     \
      {idx, 4, "Mapped object 4", T::kUnsigned32, A::kRw, 0, false, false},     \
      {idx, 5, "Mapped object 5", T::kUnsigned32, A::kRw, 0, false, false},     \
      {idx, 6, "Mapped object 6", T::kUnsigned32, A::kRw, 0, false, false},     \
      {idx, 7, "Mapped object 7", T::kUnsigned32, A::kRw, 0, false, false}, {   \
    idx, 8, "Mapped object 8", T::kUnsigned32, A::kRw, 0, false, false          \
  }
// A PDO communication record: COB-ID ($NODEID + base; bit 31 = not valid) and transmission type.
#define CDPR_COMM(idx, cob, type)                                                     \
  {idx, 0, "Highest sub-index supported", T::kUnsigned8, A::kConst, 2, false, false}, \
      {idx, 1, "COB-ID", T::kUnsigned32, A::kRw, cob, true, false}, {                 \
    idx, 2, "Transmission type", T::kUnsigned8, A::kRw, type, false, false            \
  }

// Factory defaults of a CiA 402 servo: RPDO1 target position on SYNC, RPDO2 controlword on
// arrival, TPDO1 statusword + position actual on every SYNC, TPDO2 statusword on change (off).
constexpr OdSubEntry kEntries[] = {
    {0x1000, 0, "Device type", T::kUnsigned32, A::kConst, kVirtualDriveDeviceType, false, false},
    {0x1001, 0, "Error register", T::kUnsigned8, A::kRo, 0, false, false},
    {0x1005, 0, "COB-ID SYNC message", T::kUnsigned32, A::kRw, 0x80, false, false},
    {0x1016, 0, "Highest sub-index supported", T::kUnsigned8, A::kConst, 1, false, false},
    {0x1016, 1, "Consumer heartbeat time 1", T::kUnsigned32, A::kRw, 0, false, false},
    {0x1017, 0, "Producer heartbeat time", T::kUnsigned16, A::kRw, 0, false, false},
    {0x1018, 0, "Highest sub-index supported", T::kUnsigned8, A::kConst, 3, false, false},
    {0x1018, 1, "Vendor-ID", T::kUnsigned32, A::kRo, 0, false, false},
    {0x1018, 2, "Product code", T::kUnsigned32, A::kRo, 0x0402, false, false},
    {0x1018, 3, "Revision number", T::kUnsigned32, A::kRo, 0x00010000, false, false},
    CDPR_COMM(0x1400, 0x200, 1),
    CDPR_COMM(0x1401, 0x300, 255),
    CDPR_MAP(0x1600, 1, 0x607A0020u, 0),
    CDPR_MAP(0x1601, 1, 0x60400010u, 0),
    CDPR_COMM(0x1800, 0x180, 1),
    CDPR_COMM(0x1801, 0x80000280u, 255),
    CDPR_MAP(0x1A00, 2, 0x60410010u, 0x60640020u),
    CDPR_MAP(0x1A01, 1, 0x60410010u, 0),
    {0x6007, 0, "Abort connection option code", T::kInteger16, A::kRw, 1, false, false},
    {0x6040, 0, "Controlword", T::kUnsigned16, A::kRw, 0, false, true},
    {0x6041, 0, "Statusword", T::kUnsigned16, A::kRo, 0, false, true},
    {0x6060, 0, "Modes of operation", T::kInteger8, A::kRw, 8, false, true},
    {0x6061, 0, "Modes of operation display", T::kInteger8, A::kRo, 8, false, true},
    // Factory reactions unlike the master's (so that its writes show): a quick stop on the ramp then
    // switch on disabled; a fault disables at once; a ramp steep enough to be a step.
    {0x605A, 0, "Quick stop option code", T::kInteger16, A::kRw, 2, false, false},
    {0x605E, 0, "Fault reaction option code", T::kInteger16, A::kRw, 0, false, false},
    {0x6064, 0, "Position actual value", T::kInteger32, A::kRo, 0, false, true},
    {0x6065, 0, "Following error window", T::kUnsigned32, A::kRw, 0xFFFFFFFFu, false, false},
    // The motor's rated torque in mN·m (the drive's own: the robot file's sim.drives.rated_torque
    // in a simulation), and the torque actual in per mille of it, mappable into a TPDO.
    {0x6076, 0, "Motor rated torque", T::kUnsigned32, A::kRo, 2000, false, false},
    {0x6077, 0, "Torque actual value", T::kInteger16, A::kRo, 0, false, true},
    {0x607A, 0, "Target position", T::kInteger32, A::kRw, 0, false, true},
    {0x6085, 0, "Quick stop deceleration", T::kUnsigned32, A::kRw, 0xFFFFFFFFu, false, false},
    {0x60C2, 0, "Highest sub-index supported", T::kUnsigned8, A::kConst, 2, false, false},
    // 0 (the default): the interpolation period is the SYNC interval as received.
    {0x60C2, 1, "Interpolation time period value", T::kUnsigned8, A::kRw, 0, false, false},
    {0x60C2, 2, "Interpolation time index", T::kInteger8, A::kRw, 0xFDu, false, false},   // -3: ms
    {0x6502, 0, "Supported drive modes", T::kUnsigned32, A::kConst, 0x80, false, false},  // bit 7: CSP
};
#undef CDPR_MAP
#undef CDPR_COMM
}  // namespace

int od_type_bytes(OdType t) {
  switch (t) {
    case OdType::kInteger8:
    case OdType::kUnsigned8:
      return 1;
    case OdType::kInteger16:
    case OdType::kUnsigned16:
      return 2;
    case OdType::kInteger32:
    case OdType::kUnsigned32:
      return 4;
  }
  return 4;
}

bool od_type_signed(OdType t) {
  return t == OdType::kInteger8 || t == OdType::kInteger16 || t == OdType::kInteger32;
}

const char* od_access_name(OdAccess a) {
  switch (a) {
    case OdAccess::kRo:
      return "ro";
    case OdAccess::kRw:
      return "rw";
    case OdAccess::kConst:
      return "const";
  }
  return "ro";
}

const OdObject* virtual_drive_objects(int& count) {
  count = static_cast<int>(sizeof kObjects / sizeof kObjects[0]);
  return kObjects;
}

const OdSubEntry* virtual_drive_entries(int& count) {
  count = static_cast<int>(sizeof kEntries / sizeof kEntries[0]);
  return kEntries;
}

const OdObject* virtual_drive_object(std::uint16_t index) {
  for (const OdObject& o : kObjects)
    if (o.index == index) return &o;
  return nullptr;
}

const OdSubEntry* virtual_drive_entry(std::uint16_t index, std::uint8_t subindex) {
  for (const OdSubEntry& e : kEntries)
    if (e.index == index && e.subindex == subindex) return &e;
  return nullptr;
}

bool virtual_drive_dummy(std::uint16_t index) {
  return index >= 0x0002 && index <= 0x0007;
}

}  // namespace cdpr::host
