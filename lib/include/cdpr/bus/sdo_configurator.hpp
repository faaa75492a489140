// One drive's configuration at bring-up (a CiA 301 SDO client reduced to what the master needs):
// a fixed list of expedited downloads, sent one at a time, each answered before the next; an abort
// or a silence longer than the timeout is a fault of that drive. The list may also hold uploads of
// what the master only wants to know (0x6076, the rated torque its 0x6077 is relative to): their
// values are kept, and a drive that lacks the object (an abort) reads 0 instead of faulting.
#pragma once

#include <cstdint>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/bus/master_context.hpp"

namespace cdpr::bus {

inline constexpr int kMaxConfigSdos = 40;  // packed: 34 writes

struct SdoWrite {
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint32_t value;
  std::uint8_t size;  // bytes: 1, 2 or 4
  bool read = false;  // an upload: `value` is what the drive answered (0 after an abort)
};

class SdoConfigurator {
 public:
  // An empty list for `node`.
  void clear(std::uint8_t node);
  // Appends a write; false (and nothing added) when the list is full.
  bool add(std::uint16_t index, std::uint8_t subindex, std::uint32_t value, std::uint8_t size);
  // Appends an upload; false when the list is full.
  bool add_read(std::uint16_t index, std::uint8_t subindex);
  // The value an upload of (index, subindex) read, 0 when it was not read (yet) or the drive lacks it.
  std::uint32_t read_value(std::uint16_t index, std::uint8_t subindex) const;
  int count() const { return count_; }
  const SdoWrite& write(int k) const { return writes_[k]; }
  bool done() const { return next_ >= count_; }

  enum class Progress { kDone, kBusy, kTimedOut };
  // Sends the next write when none is in flight; kTimedOut (with kSdoTimeout raised for `drive`)
  // when the one in flight has waited longer than `timeout_us`.
  Progress process(std::uint64_t now, std::uint32_t timeout_us, int drive, MasterContext& master);
  // A response of this drive's server: false when it is not the one awaited (nothing changes); an
  // abort raises kSdoAbort for `drive`, a confirmation moves on to the next write.
  bool on_response(const SdoResponse& r, int drive, MasterContext& master);

 private:
  SdoWrite writes_[kMaxConfigSdos] = {};
  int count_ = 0;
  int next_ = 0;
  bool waiting_ = false;
  std::uint64_t sent_us_ = 0;
  std::uint8_t node_ = 0;
};

}  // namespace cdpr::bus
