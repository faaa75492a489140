#include "cdpr/host/canopen/device_description.hpp"

#include <fcntl.h>
#include <ini.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <unordered_set>

#include <fmt/format.h>

#include "cdpr/host/io/bounded_file.hpp"

namespace cdpr::host::canopen {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Linear in the file: each section's name and each key of the current section are looked up in a
// hash set (they were searched in lists: 40 000 sections took 59 s), and the counts are capped while
// parsing, so a crafted file is refused before it costs more than the cap's worth.
struct ParseState {
  DeviceDescription* d = nullptr;
  std::string error;
  std::unordered_set<std::string> sections;  // lower case
  std::unordered_set<std::string> keys;      // of the current section, lower case
  std::string current;                       // the current section, lower case
  std::size_t entries = 0;
};

int on_key(void* user, const char* section, const char* name, const char* value) {
  auto* st = static_cast<ParseState*>(user);
  std::vector<IniSection>& sections = st->d->sections;
  const std::string sec = lower(section);
  if (sections.empty() || st->current != sec) {
    if (!st->sections.insert(sec).second) {
      st->error = fmt::format("section [{}] appears twice", section);
      return 0;
    }
    if (sections.size() >= kMaxEdsSections) {
      st->error = fmt::format("more than {} sections (a device description has a few thousand)", kMaxEdsSections);
      return 0;
    }
    sections.push_back(IniSection{section, {}});
    st->current = sec;
    st->keys.clear();
  }
  IniSection& s = sections.back();
  if (!st->keys.insert(lower(name)).second) {
    st->error = fmt::format("[{}] {} is given twice", section, name);
    return 0;
  }
  if (++st->entries > kMaxEdsKeys) {
    st->error = fmt::format("more than {} keys (a device description has some tens of thousands)", kMaxEdsKeys);
    return 0;
  }
  s.keys.emplace_back(name, value);
  return 1;
}

// CiA 306 numbers: decimal, 0x hex or 0 octal.
bool parse_number(const std::string& text, unsigned long long& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtoull(text.c_str(), &end, 0);
  return errno == 0 && end != nullptr && *end == '\0';
}

// "1016" → object 0x1016; "1016sub1" → sub-entry 1; anything else is not an object section.
bool object_section(const std::string& name, std::uint16_t& index, bool& is_sub, std::uint8_t& sub) {
  const std::string n = lower(name);
  const std::size_t at = n.find("sub");
  const std::string head = at == std::string::npos ? n : n.substr(0, at);
  if (head.size() != 4 || head.find_first_not_of("0123456789abcdef") != std::string::npos) return false;
  index = static_cast<std::uint16_t>(std::strtoul(head.c_str(), nullptr, 16));
  is_sub = at != std::string::npos;
  if (!is_sub) return true;
  const std::string tail = n.substr(at + 3);
  if (tail.empty() || tail.size() > 2 || tail.find_first_not_of("0123456789abcdef") != std::string::npos) return false;
  sub = static_cast<std::uint8_t>(std::strtoul(tail.c_str(), nullptr, 16));
  return true;
}

Error read_entry(const IniSection& s, std::uint16_t index, std::uint8_t sub, const std::string& origin, OdEntry& e) {
  auto bad = [&](const std::string& why) {
    return make_error(Status::kInvalidArgument, fmt::format("{}: [{}]: {}", origin, s.name, why));
  };
  e.index = index;
  e.subindex = sub;
  if (const std::string* v = s.find("ParameterName")) e.name = *v;
  unsigned long long n = 0;
  const std::string* type = s.find("DataType");
  if (type == nullptr || !parse_number(*type, n) || n > 0xFFFF) return bad("DataType is missing or not a number");
  e.data_type = static_cast<std::uint16_t>(n);
  const std::string* access = s.find("AccessType");
  if (access == nullptr) return bad("AccessType is missing");
  e.access = lower(*access);
  if (e.access != "ro" && e.access != "wo" && e.access != "rw" && e.access != "rwr" && e.access != "rww" &&
      e.access != "const")
    return bad("AccessType " + *access + " is not ro, wo, rw, rwr, rww or const");
  if (const std::string* v = s.find("DefaultValue")) e.default_value = *v;
  if (const std::string* v = s.find("PDOMapping")) {
    if (!parse_number(*v, n) || n > 1) return bad("PDOMapping " + *v + " is not 0 or 1");
    e.pdo_mapping = n == 1;
  }
  if (const std::string* v = s.find("ParameterValue")) e.parameter_value = *v;
  return Error::ok();
}

}  // namespace

const std::string* IniSection::find(const std::string& key) const {
  const std::string k = lower(key);
  for (const auto& kv : keys)
    if (lower(kv.first) == k) return &kv.second;
  return nullptr;
}

int OdEntry::bytes() const {
  switch (data_type) {
    case 0x0001:  // BOOLEAN
    case 0x0002:  // INTEGER8
    case 0x0005:
      return 1;  // UNSIGNED8
    case 0x0003:
    case 0x0006:
      return 2;
    case 0x0004:
    case 0x0007:
    case 0x0008:
      return 4;  // REAL32
    default:
      return 0;
  }
}

const OdEntry* DeviceDescription::find(std::uint16_t index, std::uint8_t subindex) const {
  const auto it = entries.find((static_cast<std::uint32_t>(index) << 8) | subindex);
  return it == entries.end() ? nullptr : &it->second;
}

bool DeviceDescription::has_object(std::uint16_t index) const {
  const auto it = entries.lower_bound(static_cast<std::uint32_t>(index) << 8);
  return it != entries.end() && (it->first >> 8) == index;
}

bool DeviceDescription::dummy_supported(std::uint16_t index) const {
  for (const IniSection& s : sections) {
    if (lower(s.name) != "dummyusage") continue;
    const std::string* v = s.find(fmt::format("Dummy{:04X}", index));
    unsigned long long n = 0;
    return v != nullptr && parse_number(*v, n) && n == 1;
  }
  return false;
}

std::string DeviceDescription::object_name(std::uint16_t index) const {
  const auto it = object_names.find(index);
  return it == object_names.end() ? "" : it->second;
}

Result<DeviceDescription> parse_device_description(const std::string& text, const std::string& origin) {
  DeviceDescription d;
  d.origin = origin;
  ParseState st;
  st.d = &d;
  const int rc = ini_parse_string(text.c_str(), on_key, &st);
  if (!st.error.empty()) return make_error(Status::kInvalidArgument, origin + ": " + st.error);
  if (rc != 0) return make_error(Status::kInvalidArgument, fmt::format("{}: line {}: not INI syntax", origin, rc));
  for (const IniSection& s : d.sections) {  // the objects' names first (a sub-entry may come before its object)
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    bool is_sub = false;
    if (!object_section(s.name, index, is_sub, sub) || is_sub) continue;
    const std::string* v = s.find("ParameterName");
    d.object_names[index] = v ? *v : "";
  }
  for (const IniSection& s : d.sections) {
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    bool is_sub = false;
    if (!object_section(s.name, index, is_sub, sub)) continue;
    unsigned long long type = 0;
    const std::string* object_type = s.find("ObjectType");
    if (is_sub) {
      if (d.object_names.count(index) == 0)
        return make_error(Status::kInvalidArgument,
                          fmt::format("{}: [{}] has no object [{:04X}]", origin, s.name, index));
    } else {
      // ObjectType defaults to 7 (VAR) in CiA 306; arrays and records describe their sub-entries,
      // or (CompactSubObj=N) stand for sub-entries 1..N of their own type and access.
      if (object_type != nullptr && !parse_number(*object_type, type))
        return make_error(Status::kInvalidArgument,
                          fmt::format("{}: [{}]: ObjectType {} is not a number", origin, s.name, *object_type));
      unsigned long long compact = 0;
      const std::string* c = s.find("CompactSubObj");
      if (c != nullptr && (!parse_number(*c, compact) || compact > 254))
        return make_error(Status::kInvalidArgument,
                          fmt::format("{}: [{}]: CompactSubObj {} is not 0..254", origin, s.name, *c));
      if (compact > 0) {
        OdEntry e;
        if (Error err = read_entry(s, index, 1, origin, e)) return err;
        for (unsigned k = 1; k <= compact; ++k) {
          e.subindex = static_cast<std::uint8_t>(k);
          d.entries[(static_cast<std::uint32_t>(index) << 8) | k] = e;
        }
        OdEntry count{index, 0, "Highest sub-index supported", 0x0005, "ro", std::to_string(compact), false, {}};
        d.entries[static_cast<std::uint32_t>(index) << 8] = count;
        continue;
      }
      if (object_type != nullptr && type != 7) continue;
    }
    OdEntry e;
    if (Error err = read_entry(s, index, sub, origin, e)) return err;
    d.entries[(static_cast<std::uint32_t>(index) << 8) | sub] = e;
  }
  return d;
}

Result<DeviceDescription> load_device_description(const std::string& path) {
  // A regular file of at most kMaxEdsBytes, refused before it is read (eds: /dev/zero read 2.1 GB).
  auto text = read_bounded_file(path, FileRules::input(kMaxEdsBytes), "a CiA 306 device description");
  if (!text) return text.error();
  return parse_device_description(*text, path);
}

std::string device_description_text(const DeviceDescription& d) {
  std::string out;
  for (const IniSection& s : d.sections) {
    if (!out.empty()) out += "\n";
    out += "[" + s.name + "]\n";
    for (const auto& kv : s.keys) out += kv.first + "=" + kv.second + "\n";
  }
  return out;
}

void set_key(DeviceDescription& d, const std::string& section, const std::string& key, const std::string& value) {
  for (IniSection& s : d.sections) {
    if (lower(s.name) != lower(section)) continue;
    for (auto& kv : s.keys) {
      if (lower(kv.first) == lower(key)) {
        kv.second = value;
        return;
      }
    }
    s.keys.emplace_back(key, value);
    return;
  }
  d.sections.push_back(IniSection{section, {{key, value}}});
}

Error write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  auto fail = [&](const char* what) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    return make_error(Status::kInvalidArgument, fmt::format("{}: {} failed: {}", path, what, why));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail("open");
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return fail("write");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    return fail("fsync");
  }
  if (::close(fd) != 0) return fail("close");
  if (::rename(tmp.c_str(), path.c_str()) != 0) return fail("rename");
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return Error::ok();
}

}  // namespace cdpr::host::canopen
