// The CANopen (CiA 301) messages the winch bus uses, encoded and decoded without heap:
// NMT, SYNC (optional counter), EMCY, heartbeat/boot-up, expedited SDO, and PDOs of a mapping.
// Decoders never trust a frame: a wrong length, identifier or command returns false.
#pragma once

#include <cstdint>

#include "cdpr/bus/can_frame.hpp"

namespace cdpr::bus {

// Function codes (predefined connection set).
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kRpdo2Base = 0x300;
inline constexpr std::uint32_t kSdoTxBase = 0x580;  // server → client
inline constexpr std::uint32_t kSdoRxBase = 0x600;  // client → server
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

enum class NmtState : std::uint8_t { kBootUp = 0x00, kStopped = 0x04, kOperational = 0x05, kPreOperational = 0x7F };

CanFrame nmt_frame(NmtCommand command, std::uint8_t node);  // node 0 = all
bool decode_nmt(const CanFrame& f, NmtCommand& command, std::uint8_t& node);

CanFrame sync_frame();
CanFrame sync_frame(std::uint8_t counter);  // 1..240 (CiA 301)

CanFrame heartbeat_frame(std::uint8_t node, NmtState state);
bool decode_heartbeat(const CanFrame& f, std::uint8_t& node, NmtState& state);

struct Emergency {
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;
  std::uint8_t vendor[5] = {0, 0, 0, 0, 0};
};
CanFrame emcy_frame(std::uint8_t node, const Emergency& e);
bool decode_emcy(const CanFrame& f, std::uint8_t& node, Emergency& e);

// Expedited SDO (≤ 4 bytes).
struct SdoRequest {
  bool write = true;  // download (write) or upload (read)
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t value = 0;  // for a write
  std::uint8_t size = 4;    // 1, 2 or 4 bytes
};
struct SdoResponse {
  bool abort = false;
  bool write = true;  // response to a download
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t value = 0;  // upload data, or the abort code
  std::uint8_t size = 4;
};
inline constexpr std::uint32_t kSdoAbortTimeout = 0x05040000u;
inline constexpr std::uint32_t kSdoAbortUnknownCommand = 0x05040001u;
inline constexpr std::uint32_t kSdoAbortNoObject = 0x06020000u;
inline constexpr std::uint32_t kSdoAbortValueRange = 0x06090030u;

CanFrame sdo_request_frame(std::uint8_t node, const SdoRequest& r);
bool decode_sdo_request(const CanFrame& f, std::uint8_t& node, SdoRequest& r);
CanFrame sdo_response_frame(std::uint8_t node, const SdoResponse& r);
bool decode_sdo_response(const CanFrame& f, std::uint8_t& node, SdoResponse& r);

// A PDO mapping: up to 8 entries, at most 64 bits; a zero index is a dummy entry (skipped bytes).
struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t bits = 0;  // 8, 16 or 32
};
struct PdoMapping {
  int count = 0;
  PdoEntry entries[8];
  int bytes() const;
  std::uint32_t mapping_word(int k) const;  // the 0x16xx/0x1Axx sub-entry: index<<16 | sub<<8 | bits
};
// values[k] for entries[k]; false when the mapping exceeds 8 bytes.
bool encode_pdo(std::uint32_t cob_id, const PdoMapping& m, const std::uint32_t* values, CanFrame& out);
bool decode_pdo(const CanFrame& f, const PdoMapping& m, std::uint32_t* values);

}  // namespace cdpr::bus
