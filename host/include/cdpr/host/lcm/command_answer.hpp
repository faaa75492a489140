// Which event answers which command. Every answer names the command it answers (its sender and
// counter, event_t.sender/counter) and is signed by the program (event_t's signature), so that
// cdpr-command takes only its own answer from the controller it was told, never anyone else's
// event (a refusal of a flood, a replayed capture).
//
// The program's own answers (a refusal by the listener: authentication, bounds, busy; the note of
// an ENABLE or a SHUTDOWN while the drives were never up) name the command when they are made. The
// controller's answers (a move started, a stop along the path, a quick stop, a fault reset, the
// drives disabled, its own refusal of a command its state cannot take) come from the control
// thread, which knows no sender: the listener books each command it hands to the cycle
// (AnswerBook::add, a serial), deliver() says up to which serial the cycle has taken
// (CommandListener::delivered()), the observer tags the step's events with it, and the publisher
// binds each event to the booked commands it answers that were delivered before it (bind).
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

#include "cdpr/command_t.hpp"
#include "cdpr/control/event.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/event_t.hpp"
#include "cdpr/host/control/plan_record.hpp"

namespace cdpr::host {

// The codes of event_t besides control::EventCode's (host/lcm/types/event_t.lcm).
inline constexpr int kEventCommandRefused = 100;  // refused by the program (listener: auth, bounds, state)
inline constexpr int kEventProgramNote = 101;     // a note of the program (a command taken, the way out)

// An event_t's fields naming the command it answers.
inline void fill(const AnswerTo& to, cdpr::event_t& e) {
  e.sender = to.sender;
  e.counter = to.counter;
  e.command = to.command;
  e.check = to.check;
  e.counter_floor = to.counter_floor;
}

// The command_t code of a controller command (control::Command), 0 for none.
inline std::int8_t command_code(control::Command c) {
  switch (c) {
    case control::Command::kStart:
      return cdpr::command_t::ENABLE;
    case control::Command::kSubmit:
      return cdpr::command_t::MOVE;
    case control::Command::kStop:
      return cdpr::command_t::STOP;
    case control::Command::kQuickStop:
      return cdpr::command_t::QUICK_STOP;
    case control::Command::kReset:
      return cdpr::command_t::RESET;
    case control::Command::kShutdown:
      return cdpr::command_t::SHUTDOWN;
  }
  return 0;
}

// Whether the controller's event `e` answers a command of kind `command` (a command_t code).
inline bool controller_answers(std::int8_t command, const control::Event& e) {
  using control::EventCode;
  if (e.code == EventCode::kCommandRefused) return command_code(static_cast<control::Command>(e.detail)) == command;
  switch (command) {
    case cdpr::command_t::MOVE:
      return e.code == EventCode::kMoveStarted || e.code == EventCode::kMoveRefused;
    case cdpr::command_t::STOP:  // a shaped stop along the path
      return e.code == EventCode::kStopStarted;
    case cdpr::command_t::QUICK_STOP:
      return e.code == EventCode::kQuickStop;
    case cdpr::command_t::RESET:
      return e.code == EventCode::kFaultReset;
    case cdpr::command_t::SHUTDOWN:  // the drives disabled (a move in progress is aborted first)
      return e.code == EventCode::kShutdown;
    case cdpr::command_t::ENABLE:  // the drives being brought up
      return e.code == EventCode::kStateChanged &&
             e.detail2 == static_cast<std::uint32_t>(control::ControllerState::kBringUp);
    default:
      return false;
  }
}

// Whether a received answer says the command was carried out (else it was refused). A STOP or a
// QUICK_STOP the controller's state cannot take (nothing moving, the drives off) leaves the robot
// as the operator wants it: said so, not a failure.
enum class Outcome { kDone, kNothingToDo, kRefused };
inline Outcome outcome(const cdpr::event_t& e) {
  const bool stop_like = e.command == cdpr::command_t::STOP || e.command == cdpr::command_t::QUICK_STOP;
  if (e.code == static_cast<std::int16_t>(control::EventCode::kCommandRefused))
    return stop_like && e.status == static_cast<std::int8_t>(Status::kWrongState) ? Outcome::kNothingToDo
                                                                                  : Outcome::kRefused;
  if (e.code == kEventCommandRefused || e.code == static_cast<std::int16_t>(control::EventCode::kMoveRefused))
    return Outcome::kRefused;
  return Outcome::kDone;
}

// The commands handed to the cycle and not yet answered (the LCM and planner threads add, the
// publisher binds; never the control thread). Fixed capacity: the oldest is forgotten first, and
// one not answered within 30 s is forgotten (a stop the controller took silently: its move had just
// ended). A command is bound only to events of steps that took it, never to an earlier one's.
class AnswerBook {
 public:
  static constexpr int kCapacity = 64;
  // Books a command about to be handed to the cycle; its serial (deliver() reports the last one taken).
  std::uint32_t add(const AnswerTo& to) {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry& e = entries_[next_ % kCapacity];
    e.serial = ++serial_;
    e.to = to;
    e.live = true;
    e.booked = std::chrono::steady_clock::now();
    ++next_;
    return e.serial;
  }
  std::uint32_t last_serial() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return serial_;
  }
  // The booked commands `e` answers among those delivered (serial <= delivered): each is returned
  // once (at most `max` into `out`), and forgotten.
  int bind(const control::Event& e, std::uint32_t delivered, AnswerTo* out, int max) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    int n = 0;
    for (Entry& entry : entries_) {
      if (entry.live && now - entry.booked > kLifetime) entry.live = false;  // its client has long given up
      if (n >= max) break;
      if (entry.live && entry.serial <= delivered && controller_answers(entry.to.command, e)) {
        out[n++] = entry.to;
        entry.live = false;
      }
    }
    return n;
  }

 private:
  static constexpr std::chrono::seconds kLifetime{30};
  struct Entry {
    std::uint32_t serial = 0;
    AnswerTo to;
    bool live = false;
    std::chrono::steady_clock::time_point booked;
  };
  mutable std::mutex mutex_;
  Entry entries_[kCapacity];
  std::uint32_t serial_ = 0, next_ = 0;
};

}  // namespace cdpr::host
