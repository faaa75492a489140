// Which controller event answers which command (host/lcm/command_answer.hpp): a command is bound
// only to an event of its kind from a step that took it (serial <= delivered), once; a controller's
// refusal answers the command it names, no other; the outcome a client reports.
#include <gtest/gtest.h>

#include "cdpr/host/lcm/command_answer.hpp"

namespace cdpr::host {
namespace {

AnswerTo to(std::int8_t command, std::int64_t counter) {
  AnswerTo a;
  a.sender = 7;
  a.counter = counter;
  a.command = command;
  return a;
}

control::Event event(control::EventCode code, std::uint32_t detail = 0, std::uint32_t detail2 = 0) {
  control::Event e;
  e.code = code;
  e.detail = detail;
  e.detail2 = detail2;
  return e;
}

TEST(AnswerBook, AnEventAnswersOnlyDeliveredCommandsOfItsKindOnce) {
  AnswerBook book;
  AnswerTo out[8];
  const std::uint32_t stop = book.add(to(cdpr::command_t::STOP, 1));
  const control::Event started = event(control::EventCode::kStopStarted);
  EXPECT_EQ(book.bind(started, stop - 1, out, 8), 0) << "bound before the cycle took it";
  const std::uint32_t move = book.add(to(cdpr::command_t::MOVE, 2));
  EXPECT_EQ(book.bind(event(control::EventCode::kQuickStop), move, out, 8), 0) << "a quick stop answered a stop";
  ASSERT_EQ(book.bind(started, move, out, 8), 1);
  EXPECT_EQ(out[0].counter, 1);
  EXPECT_EQ(book.bind(started, move, out, 8), 0) << "answered twice";
  // The controller's refusal of a submit answers the move, and not a reset.
  book.add(to(cdpr::command_t::RESET, 3));
  const control::Event refused =
      event(control::EventCode::kCommandRefused, static_cast<std::uint32_t>(control::Command::kSubmit));
  ASSERT_EQ(book.bind(refused, book.last_serial(), out, 8), 1);
  EXPECT_EQ(out[0].counter, 2);
  // ENABLE: the state changed to bring-up, not any state change.
  book.add(to(cdpr::command_t::ENABLE, 4));
  const auto bring_up = static_cast<std::uint32_t>(control::ControllerState::kBringUp);
  const auto holding = static_cast<std::uint32_t>(control::ControllerState::kHolding);
  EXPECT_EQ(book.bind(event(control::EventCode::kStateChanged, 0, holding), book.last_serial(), out, 8), 0);
  ASSERT_EQ(book.bind(event(control::EventCode::kStateChanged, 0, bring_up), book.last_serial(), out, 8), 1);
  EXPECT_EQ(out[0].counter, 4);
}

TEST(AnswerOutcome, AStopWithNothingToStopIsNotARefusalAndEveryOtherRefusalIs) {
  cdpr::event_t e{};
  e.code = static_cast<std::int16_t>(control::EventCode::kCommandRefused);
  e.status = static_cast<std::int8_t>(Status::kWrongState);
  e.command = cdpr::command_t::STOP;
  EXPECT_EQ(outcome(e), Outcome::kNothingToDo);
  e.command = cdpr::command_t::RESET;
  EXPECT_EQ(outcome(e), Outcome::kRefused);
  e.code = kEventCommandRefused;  // the listener's: authentication, bounds, permission
  e.command = cdpr::command_t::STOP;
  EXPECT_EQ(outcome(e), Outcome::kRefused);
  e.code = static_cast<std::int16_t>(control::EventCode::kMoveRefused);
  e.command = cdpr::command_t::MOVE;
  EXPECT_EQ(outcome(e), Outcome::kRefused);
  e.code = static_cast<std::int16_t>(control::EventCode::kMoveStarted);
  EXPECT_EQ(outcome(e), Outcome::kDone);
}

}  // namespace
}  // namespace cdpr::host
