// What a program reports of a move it planned (PlanRecord: the PLAN channel's content, and its own
// summary) and which command a report answers (AnswerTo): plain types of the programs' layer, below
// host/lcm (which publishes them) and host/app (which plans a program's own goals): docs/architecture.md.
#pragma once

#include <cstdint>
#include <string>

#include "cdpr/control/move_check.hpp"
#include "cdpr/motion/planner.hpp"

namespace cdpr::host {

// The command an answer answers (command 0: none).
struct AnswerTo {
  std::int64_t sender = 0, counter = 0;
  std::int8_t command = 0;         // a command_t code
  std::int8_t check = 0;           // auth::Check of an authentication refusal
  std::int64_t counter_floor = 0;  // a replayed counter: the last accepted
};

// A checked move for the PLAN channel (what was asked, and the verdict).
struct PlanRecord {
  std::uint64_t utime = 0;
  LawKind law = LawKind::kShaped;
  ShaperKind shaper = ShaperKind::kMulti;
  Plan plan;
  PlanReport report;
  control::MoveReport check;
  std::string text;  // the verdict in words ("accepted", or why not)
  AnswerTo answer;   // the MOVE command it answers (command 0: a goal of the program's options)
};

}  // namespace cdpr::host
