// The one table of exit statuses of every program (cdpr, cdpr-sim, winch-controller, cdpr-drives,
// cdpr-command), derived from the Status that ended the run, so that a script, systemd
// (RestartPreventExitStatus=2) and a person read one meaning (docs/cli.md, "Exit status").
#pragma once

#include "cdpr/status.hpp"

namespace cdpr::host {

enum class ExitCode : int {
  kDone = 0,              // done, or a commanded shutdown
  kRefused = 1,           // a refusal, a fault or a failure at run time (a move or pose refused, an output not written)
  kBadConfiguration = 2,  // bad configuration or usage: fix the file or the options (no restart)
  kTransient = 3,         // not there yet (a network, a CAN interface down, no answer): a retry may succeed
};

// When the Status ended the program: before its work began (reading its options, files and robot,
// opening its bus: a program that cannot start as configured must not be restarted as it is), or
// while it worked (a CLI query answered, a move planned, the cycle running).
enum class When { kStarting, kRunning };

// What the Status that ended a run means for its exit: the input's fault (2), the world's for now
// (3), or a refusal or failure of what was asked (1). While starting, every cause but a transient one
// is the configuration's.
constexpr ExitCode exit_code_of(Status s, When when = When::kRunning) {
  if (when == When::kStarting && s != Status::kOk && s != Status::kUnavailable) return ExitCode::kBadConfiguration;
  switch (s) {
    case Status::kOk:
      return ExitCode::kDone;
    case Status::kInvalidRobot:
    case Status::kInvalidArgument:
    case Status::kNotFinite:
    case Status::kWinchMismatch:
    case Status::kBusOverload:
    case Status::kOutOfRange:
    case Status::kCapacityExceeded:  // an input over a stated cap (a file, a table): the input's fault
      return ExitCode::kBadConfiguration;
    case Status::kUnavailable:
      return ExitCode::kTransient;
    default:
      return ExitCode::kRefused;
  }
}

constexpr int exit_status(Status s, When when = When::kRunning) {
  return static_cast<int>(exit_code_of(s, when));
}
constexpr int exit_status(ExitCode c) {
  return static_cast<int>(c);
}

constexpr const char* exit_code_meaning(ExitCode c) {
  switch (c) {
    case ExitCode::kDone:
      return "done";
    case ExitCode::kRefused:
      return "a refusal or a fault at run time";
    case ExitCode::kBadConfiguration:
      return "bad configuration or usage: fix the robot file or the options (no restart)";
    case ExitCode::kTransient:
      return "transient: not there yet; a restart may fix it";
  }
  return "?";
}

}  // namespace cdpr::host
