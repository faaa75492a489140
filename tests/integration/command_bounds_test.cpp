// Every number of a goal is bounded before it is used: the generator's period count cannot overflow
// (T = 1e17, 1e308 used to be undefined behaviour and a dry run of zero steps, accepted), and the
// COMMAND decoder refuses T, alpha and goal coordinates beyond their bounds, naming the bound, and
// echoes text from the wire truncated and escaped.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cdpr/command_t.hpp"
#include "cdpr/control/move_check.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"
#include "cdpr/motion/planner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

// The decoder's Error as the test reads it: its status, and its message in `why`.
Status status_of(const host::Error& e, std::string& why) {
  why = e.message;
  return e.status;
}

const Vec6<double> kStart = test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12);
const Vec6<double> kGoal = test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0);

TEST(GeneratorBounds, AHugeDurationIsOutOfRangeNotAnOverflowOrAnEmptyDryRun) {
  const Robot robot = test::load_robot("unibo-4cable");
  EquilibriumAnalysis start;
  ASSERT_EQ(analyse_at_controlled(robot, test::controlled(4), kStart, AnalysisOptions{}, start), Status::kOk);
  control::SetpointLimits limits;
  limits.n = 4;
  for (int i = 0; i < 4; ++i) limits.cable[i] = bus::WinchLimits{2.0, 10.0};
  for (double T : {1e17, 1e308}) {
    host::MoveDefaults d;
    d.T = T;
    const MoveRequest req = d.request(start.pose, kGoal, test::controlled(4));
    Plan plan;
    PlanReport report;
    const Status planned = plan_move(robot, req, plan, report);
    ASSERT_EQ(planned, Status::kOk) << T;  // the planner takes it: the dry run is where it must stop
    control::CheckedMove move;
    EXPECT_EQ(control::check_move(robot, limits, plan, move), Status::kOutOfRange) << T;
    EXPECT_FALSE(move.accepted()) << T;
  }
}

std::vector<std::uint8_t> encode(const cdpr::command_t& c) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(c.getEncodedSize()));
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

cdpr::command_t a_move() {
  cdpr::command_t c{};
  c.command = cdpr::command_t::MOVE;
  for (int k = 0; k < 6; ++k) c.goal[k] = kGoal[k];
  return c;
}

std::string refusal(const cdpr::command_t& c, Status expected) {
  const std::vector<std::uint8_t> b = encode(c);
  cdpr::command_t out;
  MoveRequest req;
  std::string why;
  EXPECT_EQ(
      status_of(host::decode_command(b.data(), static_cast<int>(b.size()), 4, host::MoveDefaults{}, out, req), why),
      expected)
      << why;
  return why;
}

TEST(CommandBounds, TAlphaAndTheGoalAreRefusedBeyondTheirBoundsNamingThem) {
  EXPECT_EQ(refusal(a_move(), Status::kOk), "");
  cdpr::command_t c = a_move();
  c.T = 1e9;
  EXPECT_NE(refusal(c, Status::kOutOfRange).find("T = 1e+09 s is outside its bound [0.05, 60] s"), std::string::npos);
  c.T = 1e308;
  EXPECT_NE(refusal(c, Status::kOutOfRange).find("T = 1e+308 s"), std::string::npos);
  c.T = -1;
  EXPECT_NE(refusal(c, Status::kOutOfRange).find("T = -1 s"), std::string::npos);
  c.T = std::nan("");
  EXPECT_NE(refusal(c, Status::kNotFinite).find("not finite"), std::string::npos);
  c = a_move();
  c.alpha = 3;
  EXPECT_NE(refusal(c, Status::kOutOfRange).find("alpha = 3 is outside its bound"), std::string::npos);
  c = a_move();
  c.goal[1] = 1e30;
  EXPECT_NE(refusal(c, Status::kOutOfRange).find("goal y = 1e+30"), std::string::npos);
}

// A goal over LCM holds the program's controlled coordinates (--controlled, in MoveDefaults), not
// always the robot's default: the same goal as the program's --to.
TEST(CommandBounds, AGoalHoldsTheProgramsControlledCoordinates) {
  cdpr::command_t c{};
  c.command = cdpr::command_t::MOVE;
  for (int k = 0; k < 6; ++k) c.goal[k] = kGoal[k];
  std::vector<std::uint8_t> b(static_cast<std::size_t>(c.getEncodedSize()));
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  const int x_y_z_e1[4] = {0, 1, 2, 3};
  host::MoveDefaults d;
  ASSERT_EQ(make_split(4, x_y_z_e1, d.controlled), Status::kOk);
  cdpr::command_t out;
  MoveRequest req;
  std::string why;
  ASSERT_EQ(status_of(host::decode_command(b.data(), static_cast<int>(b.size()), 4, d, out, req), why), Status::kOk)
      << why;
  EXPECT_EQ(req.controlled.dependent_at(3), 3);  // e1 held
  EXPECT_EQ(req.controlled.free_at(1), 5);       // e3 free
  ASSERT_EQ(
      status_of(host::decode_command(b.data(), static_cast<int>(b.size()), 4, host::MoveDefaults{}, out, req), why),
      Status::kOk);
  EXPECT_EQ(req.controlled.dependent_at(3), 5);  // the default: x y z e3
}

TEST(CommandBounds, TextFromTheWireIsEchoedTruncatedAndEscaped) {
  cdpr::command_t c = a_move();
  c.law = "\x1b[2J\x1b[31mred\nline";
  const std::string why = refusal(c, Status::kInvalidArgument);
  EXPECT_NE(why.find("\\x1b[2J"), std::string::npos) << why;
  EXPECT_EQ(why.find('\x1b'), std::string::npos) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  c.law = std::string(300, 'L');  // within one datagram's bound, beyond the echo's
  const std::string cut = refusal(c, Status::kInvalidArgument);
  EXPECT_NE(cut.find("... (300 bytes)"), std::string::npos) << cut;
  EXPECT_LT(cut.size(), 120u) << cut;
  c.law = std::string(600, 'L');  // beyond a command's size: malformed, unread
  EXPECT_NE(refusal(c, Status::kInvalidArgument).find("malformed"), std::string::npos);
}

}  // namespace
}  // namespace cdpr
