// Which event on a program's EVENTS channel answers a command (cdpr-command --wait prints it): the
// program's refusal (code 100) or the controller's (its gate: a STOP while holding), else the
// controller's own acknowledgement of that command. Each command is matched by what the controller
// reports when it carries the command out, so a STOP or a SHUTDOWN that was obeyed is never "no answer"
// (they were: cdpr-command matched only a move's events and refusals).
#pragma once

#include <cstdint>
#include <string>

#include "cdpr/command_t.hpp"
#include "cdpr/control/event.hpp"
#include "cdpr/event_t.hpp"

namespace cdpr::host {

// The codes of event_t besides control::EventCode's (host/lcm/types/event_t.lcm).
inline constexpr int kEventCommandRefused = 100;  // refused by the program (listener: auth, bounds, state)
inline constexpr int kEventProgramNote = 101;     // a note of the program (a command taken, the way out)

// Whether `e` answers `command` (a cdpr::command_t constant: MOVE ... ENABLE).
inline bool answers_command(std::int8_t command, const cdpr::event_t& e) {
  using control::EventCode;
  const auto is = [&e](EventCode c) { return e.code == static_cast<std::int16_t>(c); };
  if (e.code == kEventCommandRefused || is(EventCode::kCommandRefused)) return true;
  // A program's note starting with the command's name: "ENABLE command: ...", "shutdown command: ..."
  // (winch-controller told to shut down before its drives were ever enabled: no controller event).
  const auto note = [&e](const char* prefix) {
    return e.code == kEventProgramNote && e.text.compare(0, std::string(prefix).size(), prefix) == 0;
  };
  switch (command) {
    case cdpr::command_t::MOVE:
      return is(EventCode::kMoveStarted) || is(EventCode::kMoveRefused);
    case cdpr::command_t::STOP:  // a shaped stop along the path
      return is(EventCode::kStopStarted);
    case cdpr::command_t::QUICK_STOP:
      return is(EventCode::kQuickStop);
    case cdpr::command_t::RESET:
      return is(EventCode::kFaultReset);
    case cdpr::command_t::SHUTDOWN:  // the drives disabled (a move in progress is aborted first)
      return is(EventCode::kShutdown) || note("shutdown command");
    case cdpr::command_t::ENABLE:
      return note("ENABLE command");
    default:
      return false;
  }
}

}  // namespace cdpr::host
