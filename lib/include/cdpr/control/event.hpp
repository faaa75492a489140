// What the controller reports: plain fixed-size records (no strings, no I/O) in a fixed-capacity
// queue that the program drains outside the cycle, to print or to publish. Text is the host's job
// (host/control/event_text.hpp).
#pragma once

#include <cstdint>

#include "cdpr/status.hpp"
#include "cdpr/util/ring_buffer.hpp"

namespace cdpr::control {

enum class EventCode : std::uint8_t {
  kNone = 0,
  kStateChanged,        // the controller's state: detail = from, detail2 = to (ControllerState)
  kMasterStateChanged,  // the drive master's state: detail = from, detail2 = to (bus::MasterState)
  kFault,               // drives quick-stopped and latched. status kFault: the master's cause, detail =
                        // bus::FaultCause, detail2 = its detail (EMCY code, ...), cable = the drive
                        // (a following error: value = the error, limit = the window, in m);
                        // else the controller's cause (kSpeedLimit, kAccelerationLimit, the
                        // generator's status) with cable, value, limit, at
  kMoveStarted,         // value = the planned duration (s)
  kMoveRefused,         // status: why (kStartMismatch: cable, value = distance, limit = tolerance;
                        // kRefused: its check refused it; kWrongState: not holding)
  kMoveCompleted,       // holding at the lengths reached; value = duration (s)
  kMoveAborted,         // status: why (kFault, kWrongState on shutdown), at = time into the move
  kStopStarted,         // a shaped stop along the path: at = time into the move, value = its end (s)
  kQuickStop,           // the operator's quick stop
  kFaultReset,          // reset requested: the drives are re-enabled without a jump
  kShutdown,            // drives disabled, nodes stopped
  kCommandRefused,      // status: why; detail = the Command
};

enum class Command : std::uint8_t { kStart, kSubmit, kStop, kQuickStop, kReset, kShutdown };

struct Event {
  EventCode code = EventCode::kNone;
  Status status = Status::kOk;  // the cause, where there is one
  std::uint64_t time_us = 0;    // the step's clock
  int cable = -1;               // cable / drive index; -1: none, or the whole bus
  std::uint32_t detail = 0;     // code-specific, see EventCode
  std::uint32_t detail2 = 0;
  double value = 0.0;  // a measured quantity (m/s, m/s², m, s)
  double limit = 0.0;  // the limit it was held against
  double at = 0.0;     // time into the move (s)
};

const char* event_name(EventCode code);  // "fault", "move started", ...
const char* command_name(Command command);

inline constexpr int kEventCapacity = 64;

// Keeps the first events when full (the cause of a cascade is the one to keep) and counts the rest.
class EventQueue {
 public:
  void push(const Event& e) {
    if (!events_.push(e)) ++dropped_;
  }
  bool pop(Event& e) { return events_.pop(e); }
  int size() const { return events_.size(); }
  std::uint32_t dropped() const { return dropped_; }

 private:
  RingBuffer<Event, kEventCapacity> events_;
  std::uint32_t dropped_ = 0;
};

}  // namespace cdpr::control
