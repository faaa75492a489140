// CiA 306 device descriptions: EDS (what a device has) and DCF (what it is configured to), read with
// inih (an INI parser) into the object dictionary they describe, and written back in the same
// section order. Objects are sections "[1016]", sub-entries "[1016sub1]" (hex, case-insensitive keys).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cdpr/host/error.hpp"

namespace cdpr::host::canopen {

struct IniSection {
  std::string name;                                       // as written ("1016sub1", "DeviceInfo")
  std::vector<std::pair<std::string, std::string>> keys;  // in file order
  const std::string* find(const std::string& key) const;  // case-insensitive
};

// One entry of the object dictionary: a VAR object (subindex 0) or a sub-entry of an array/record.
struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::string name;
  std::uint16_t data_type = 0;  // CiA 301 code: 0x0007 UNSIGNED32, ...
  std::string access;           // lower case: ro, wo, rw, rwr, rww, const
  std::string default_value;    // as written (may hold $NODEID)
  bool pdo_mapping = false;
  std::optional<std::string> parameter_value;  // DCF: the configured value
  bool writable() const { return access == "rw" || access == "wo" || access == "rwr" || access == "rww"; }
  int bytes() const;  // of the data type; 0 when it is not a basic type of at most 4 bytes
};

// What a device description may hold: a vendor's EDS is some tens to hundreds of KB, a few thousand
// sections; more is refused while reading (the size before a byte is read), naming the cap.
inline constexpr long kMaxEdsBytes = 4L << 20;
inline constexpr std::size_t kMaxEdsSections = 20000;
inline constexpr std::size_t kMaxEdsKeys = 200000;

struct DeviceDescription {
  std::string origin;  // the file, for messages
  std::vector<IniSection> sections;
  std::map<std::uint32_t, OdEntry> entries;           // key index << 8 | subindex
  std::map<std::uint16_t, std::string> object_names;  // [XXXX]'s ParameterName, per object
  const OdEntry* find(std::uint16_t index, std::uint8_t subindex) const;
  bool has_object(std::uint16_t index) const;
  bool dummy_supported(std::uint16_t index) const;     // [DummyUsage] Dummy000X=1
  std::string object_name(std::uint16_t index) const;  // the ParameterName of [XXXX], or ""
};

// Reads an EDS or DCF: an INI syntax error, a missing or malformed ObjectType/DataType/AccessType
// of an object, a sub-entry without its object, or more than a cap is an error naming the file,
// line or section. Linear in the file's size. load_device_description reads only a regular file of
// at most kMaxEdsBytes (a FIFO, a device, /dev/zero are refused at once).
Result<DeviceDescription> parse_device_description(const std::string& text, const std::string& origin);
Result<DeviceDescription> load_device_description(const std::string& path);

// The text of `d` (its sections in order), e.g. after setting ParameterValue keys.
std::string device_description_text(const DeviceDescription& d);
// Sets `key` in section `section` (added at the end of it, or of the file, when missing).
void set_key(DeviceDescription& d, const std::string& section, const std::string& key, const std::string& value);

// Writes `text` to `path` the safe way: a temporary name beside it, fsync, rename, fsync of the
// directory. An error names the path and the system's reason.
Error write_file_atomically(const std::string& path, const std::string& text);

}  // namespace cdpr::host::canopen
