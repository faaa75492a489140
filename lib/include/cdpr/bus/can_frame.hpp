// A classic CAN frame with the memory layout of Linux's struct can_frame (linux/can.h), without
// the Linux header, so the firmware and SocketCAN exchange the same bytes.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cdpr::bus {

inline constexpr std::uint32_t kCanEffFlag = 0x80000000u;  // extended (29-bit) identifier
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000u;  // remote transmission request
inline constexpr std::uint32_t kCanErrFlag = 0x20000000u;  // error frame (SocketCAN)
inline constexpr std::uint32_t kCanSffMask = 0x000007FFu;
inline constexpr std::uint32_t kCanErrBusOff = 0x00000040u;  // error class of an error frame

struct CanFrame {
  std::uint32_t can_id = 0;  // 11-bit id plus the flags above
  std::uint8_t len = 0;      // 0..8
  std::uint8_t pad = 0;
  std::uint8_t res0 = 0;
  std::uint8_t len8_dlc = 0;
  alignas(8) std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};

  std::uint32_t id() const { return can_id & kCanSffMask; }
  bool is_error() const { return (can_id & kCanErrFlag) != 0; }
  bool is_remote() const { return (can_id & kCanRtrFlag) != 0; }
  bool is_extended() const { return (can_id & kCanEffFlag) != 0; }
};

static_assert(sizeof(CanFrame) == 16, "layout of struct can_frame");
static_assert(offsetof(CanFrame, len) == 4, "layout of struct can_frame");
static_assert(offsetof(CanFrame, data) == 8, "layout of struct can_frame");

inline CanFrame make_frame(std::uint32_t id, const std::uint8_t* bytes, int len) {
  CanFrame f;
  f.can_id = id & kCanSffMask;
  f.len = static_cast<std::uint8_t>(len < 0 ? 0 : (len > 8 ? 8 : len));
  for (int i = 0; i < f.len; ++i) f.data[i] = bytes[i];
  return f;
}

// Little-endian helpers (CANopen is little-endian).
inline void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace cdpr::bus
