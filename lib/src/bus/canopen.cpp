#include "cdpr/bus/canopen.hpp"

namespace cdpr::bus {

CanFrame nmt_frame(NmtCommand command, std::uint8_t node) {
  const std::uint8_t b[2] = {static_cast<std::uint8_t>(command), node};
  return make_frame(kNmtId, b, 2);
}

bool decode_nmt(const CanFrame& f, NmtCommand& command, std::uint8_t& node) {
  if (f.is_error() || f.is_remote() || f.id() != kNmtId || f.len != 2) return false;
  const std::uint8_t c = f.data[0];
  if (c != 0x01 && c != 0x02 && c != 0x80 && c != 0x81 && c != 0x82) return false;
  if (f.data[1] > 127) return false;
  command = static_cast<NmtCommand>(c);
  node = f.data[1];
  return true;
}

CanFrame sync_frame() {
  return make_frame(kSyncId, nullptr, 0);
}
CanFrame sync_frame(std::uint8_t counter) {
  return make_frame(kSyncId, &counter, 1);
}

CanFrame heartbeat_frame(std::uint8_t node, NmtState state) {
  const std::uint8_t b = static_cast<std::uint8_t>(state);
  return make_frame(kHeartbeatBase + node, &b, 1);
}

bool decode_heartbeat(const CanFrame& f, std::uint8_t& node, NmtState& state) {
  const std::uint32_t id = f.id();
  if (f.is_error() || f.is_remote() || id <= kHeartbeatBase || id > kHeartbeatBase + 127 || f.len != 1) return false;
  const std::uint8_t s = f.data[0] & 0x7F;
  if (s != 0x00 && s != 0x04 && s != 0x05 && s != 0x7F) return false;
  node = static_cast<std::uint8_t>(id - kHeartbeatBase);
  state = static_cast<NmtState>(s);
  return true;
}

CanFrame emcy_frame(std::uint8_t node, const Emergency& e) {
  std::uint8_t b[8];
  put_u16(b, e.error_code);
  b[2] = e.error_register;
  for (int i = 0; i < 5; ++i) b[3 + i] = e.vendor[i];
  return make_frame(kEmcyBase + node, b, 8);
}

bool decode_emcy(const CanFrame& f, std::uint8_t& node, Emergency& e) {
  const std::uint32_t id = f.id();
  if (f.is_error() || f.is_remote() || id <= kEmcyBase || id > kEmcyBase + 127 || f.len != 8) return false;
  node = static_cast<std::uint8_t>(id - kEmcyBase);
  e.error_code = get_u16(f.data);
  e.error_register = f.data[2];
  for (int i = 0; i < 5; ++i) e.vendor[i] = f.data[3 + i];
  return true;
}

namespace {
// Expedited transfers: the "n" field gives the unused bytes, e = 1, s = 1.
std::uint8_t expedited_command(std::uint8_t base, std::uint8_t size) {
  return static_cast<std::uint8_t>(base | ((4 - size) << 2) | 0x03);
}
bool valid_size(std::uint8_t s) {
  return s == 1 || s == 2 || s == 4;
}
std::uint32_t masked(std::uint32_t v, std::uint8_t size) {
  return size == 4 ? v : (v & ((1u << (8 * size)) - 1u));
}
}  // namespace

CanFrame sdo_request_frame(std::uint8_t node, const SdoRequest& r) {
  std::uint8_t b[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  b[0] = r.write ? expedited_command(0x20, valid_size(r.size) ? r.size : 4) : 0x40;
  put_u16(b + 1, r.index);
  b[3] = r.subindex;
  if (r.write) put_u32(b + 4, masked(r.value, valid_size(r.size) ? r.size : 4));
  return make_frame(kSdoRxBase + node, b, 8);
}

bool decode_sdo_request(const CanFrame& f, std::uint8_t& node, SdoRequest& r) {
  const std::uint32_t id = f.id();
  if (f.is_error() || f.is_remote() || id <= kSdoRxBase || id > kSdoRxBase + 127 || f.len != 8) return false;
  const std::uint8_t c = f.data[0];
  node = static_cast<std::uint8_t>(id - kSdoRxBase);
  r.index = get_u16(f.data + 1);
  r.subindex = f.data[3];
  if ((c & 0xE0) == 0x40) {  // upload initiate
    r.write = false;
    return true;
  }
  if ((c & 0xE3) == 0x23) {  // expedited download with size
    r.write = true;
    r.size = static_cast<std::uint8_t>(4 - ((c >> 2) & 0x03));
    if (!valid_size(r.size)) return false;
    r.value = masked(get_u32(f.data + 4), r.size);
    return true;
  }
  return false;  // segmented or unknown: not supported by this client/server pair
}

CanFrame sdo_response_frame(std::uint8_t node, const SdoResponse& r) {
  std::uint8_t b[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  if (r.abort)
    b[0] = 0x80;
  else if (r.write)
    b[0] = 0x60;
  else
    b[0] = expedited_command(0x40, valid_size(r.size) ? r.size : 4);
  put_u16(b + 1, r.index);
  b[3] = r.subindex;
  if (r.abort || !r.write) put_u32(b + 4, r.abort ? r.value : masked(r.value, valid_size(r.size) ? r.size : 4));
  return make_frame(kSdoTxBase + node, b, 8);
}

bool decode_sdo_response(const CanFrame& f, std::uint8_t& node, SdoResponse& r) {
  const std::uint32_t id = f.id();
  if (f.is_error() || f.is_remote() || id <= kSdoTxBase || id > kSdoTxBase + 127 || f.len != 8) return false;
  const std::uint8_t c = f.data[0];
  node = static_cast<std::uint8_t>(id - kSdoTxBase);
  r.index = get_u16(f.data + 1);
  r.subindex = f.data[3];
  r.abort = false;
  if (c == 0x80) {
    r.abort = true;
    r.value = get_u32(f.data + 4);
    return true;
  }
  if (c == 0x60) {
    r.write = true;
    return true;
  }
  if ((c & 0xE3) == 0x43) {
    r.write = false;
    r.size = static_cast<std::uint8_t>(4 - ((c >> 2) & 0x03));
    r.value = masked(get_u32(f.data + 4), r.size);
    return true;
  }
  return false;
}

int PdoMapping::bytes() const {
  int bits = 0;
  for (int k = 0; k < count; ++k) bits += entries[k].bits;
  return bits / 8;
}

std::uint32_t PdoMapping::mapping_word(int k) const {
  return (static_cast<std::uint32_t>(entries[k].index) << 16) | (static_cast<std::uint32_t>(entries[k].subindex) << 8) |
         entries[k].bits;
}

bool encode_pdo(std::uint32_t cob_id, const PdoMapping& m, const std::uint32_t* values, CanFrame& out) {
  if (m.count < 0 || m.count > 8 || m.bytes() > 8) return false;
  CanFrame f;
  f.can_id = cob_id & kCanSffMask;
  int at = 0;
  for (int k = 0; k < m.count; ++k) {
    // Whole bytes, little-endian (the sizes the mapping check admits: 8, 16 and 32 bits).
    switch (m.entries[k].bits) {
      case 8:
        f.data[at] = static_cast<std::uint8_t>(values[k]);
        at += 1;
        break;
      case 16:
        put_u16(f.data + at, static_cast<std::uint16_t>(values[k]));
        at += 2;
        break;
      case 32:
        put_u32(f.data + at, values[k]);
        at += 4;
        break;
      default:
        return false;
    }
  }
  f.len = static_cast<std::uint8_t>(at);
  out = f;
  return true;
}

bool decode_pdo(const CanFrame& f, const PdoMapping& m, std::uint32_t* values) {
  if (f.is_error() || f.is_remote() || f.len != m.bytes()) return false;
  int at = 0;
  for (int k = 0; k < m.count; ++k) {
    switch (m.entries[k].bits) {
      case 8:
        values[k] = f.data[at];
        at += 1;
        break;
      case 16:
        values[k] = get_u16(f.data + at);
        at += 2;
        break;
      case 32:
        values[k] = get_u32(f.data + at);
        at += 4;
        break;
      default:
        return false;
    }
  }
  return true;
}

}  // namespace cdpr::bus
