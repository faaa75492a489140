// One exit-status table for every program (host/exit_code.hpp, docs/cli.md "Exit status"): each
// program is run as a person would, in each way it can end, and its exit status is checked against
// the table, for `cdpr --json` against the status it printed.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

#include "cdpr/host/exit_code.hpp"
#include "program_runner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using host::ExitCode;

std::string robot(const std::string& name) {
  return std::string(CDPR_SOURCE_DIR) + "/targets/robots/" + name + ".yaml";
}
std::string bad_robot() {
  return std::string(CDPR_SOURCE_DIR) + "/tests/data/bad_robots/01-missing-mass.yaml";
}

Status status_named(const std::string& name) {
  for (int k = 0; k <= static_cast<int>(Status::kFollowingError); ++k)
    if (name == status_name(static_cast<Status>(k))) return static_cast<Status>(k);
  ADD_FAILURE() << "no Status is named " << name;
  return Status::kOk;
}

// `cdpr ... --json`: the exit status is the table's for the status printed, and the one expected.
void expect_cdpr(const std::string& args, ExitCode expected) {
  const test::ProgramResult r = test::run_program(CDPR_CLI, args, 0.0, test::Output::kStdout);
  EXPECT_EQ(r.exit_code, host::exit_status(expected)) << "cdpr " << args << "\n" << r.out;
  if (r.out.empty() || r.out[0] != '{') return;  // a parse error: CLI11's text, no JSON
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  const std::string status = j.value("status", "");
  if (status == "ok") return;
  EXPECT_EQ(r.exit_code, host::exit_status(status_named(status))) << "cdpr " << args << ": status " << status;
}

void expect_program(const char* program, const std::string& args, ExitCode expected) {
  const test::ProgramResult r = test::run_program(program, args);
  EXPECT_EQ(r.exit_code, host::exit_status(expected)) << program << " " << args << "\n" << r.out;
}

const char* kFrom = " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12";

TEST(ExitCodes, TheTableNamesEveryStatus) {
  // Configuration: the inputs' fault; transient: the world's for now; every other status a refusal.
  EXPECT_EQ(host::exit_code_of(Status::kOk), ExitCode::kDone);
  for (Status s : {Status::kInvalidRobot, Status::kInvalidArgument, Status::kNotFinite, Status::kWinchMismatch,
                   Status::kBusOverload, Status::kOutOfRange, Status::kCapacityExceeded})
    EXPECT_EQ(host::exit_code_of(s), ExitCode::kBadConfiguration) << status_name(s);
  EXPECT_EQ(host::exit_code_of(Status::kUnavailable), ExitCode::kTransient);
  for (Status s : {Status::kSlackCable, Status::kUnstable, Status::kSingular, Status::kNoConvergence, Status::kRefused,
                   Status::kFault, Status::kIoError, Status::kSpeedLimit, Status::kFollowingError})
    EXPECT_EQ(host::exit_code_of(s), ExitCode::kRefused) << status_name(s);
  // While a program starts every cause but a transient one is its configuration's.
  EXPECT_EQ(host::exit_code_of(Status::kSlackCable, host::When::kStarting), ExitCode::kBadConfiguration);
  EXPECT_EQ(host::exit_code_of(Status::kUnavailable, host::When::kStarting), ExitCode::kTransient);
  EXPECT_EQ(host::exit_code_of(Status::kOk, host::When::kStarting), ExitCode::kDone);
}

TEST(ExitCodes, Cdpr) {
  const std::string r4 = robot("unibo-4cable");
  expect_cdpr("freq --robot " + r4 + " --pose 0.36 -0.82 -0.37 0 0 0.12 --json", ExitCode::kDone);
  expect_cdpr("freq --robot " + r4 + " --pose 0.36 -0.82 --json", ExitCode::kBadConfiguration);  // CLI11: 6 numbers
  expect_cdpr("freq --robot " + r4 + " --pose 0.36 -0.82 x 0 0 0 --json", ExitCode::kBadConfiguration);  // not a number
  expect_cdpr("freq --robot /nonexistent.yaml --pose 0 0 0 0 0 0 --json", ExitCode::kBadConfiguration);
  expect_cdpr("freq --robot " + bad_robot() + " --pose 0 0 0 0 0 0 --json", ExitCode::kBadConfiguration);
  expect_cdpr("freq --robot " + r4 + " --pose 0 0 3 0 0 0 --json", ExitCode::kRefused);  // above the pulleys: slack
  expect_cdpr("plan --robot " + r4 + kFrom + " --to 1.82 0.55 -0.37 0.38 -0.25 0 --T -1 --json",
              ExitCode::kBadConfiguration);
  expect_cdpr("no-such-command", ExitCode::kBadConfiguration);
  EXPECT_EQ(test::run_program(CDPR_CLI, "--help").exit_code, 0);
}

TEST(ExitCodes, Programs) {
  const std::string r4 = robot("unibo-4cable");
  expect_program(CDPR_SIM, "--robot " + r4 + kFrom + " --rate abc --no-lcm", ExitCode::kBadConfiguration);
  expect_program(CDPR_SIM, "--robot " + bad_robot() + kFrom + " --no-lcm", ExitCode::kBadConfiguration);
  expect_program(CDPR_SIM, "--robot " + r4 + " --from 0 0 3 0 0 0 --no-lcm --quiet", ExitCode::kBadConfiguration);
  expect_program(CDPR_WINCH_CONTROLLER, "--robot " + r4 + kFrom + " --rate abc --no-lcm", ExitCode::kBadConfiguration);
  expect_program(CDPR_WINCH_CONTROLLER, "--robot " + bad_robot() + kFrom + " --no-lcm --enable-on-start",
                 ExitCode::kBadConfiguration);
  expect_program(CDPR_DRIVES, "--robot " + r4 + " --can vcan0 --rate abc", ExitCode::kBadConfiguration);
  expect_program(CDPR_DRIVES, "--robot " + bad_robot() + " --can vcan0", ExitCode::kBadConfiguration);
  expect_program(CDPR_COMMAND, "--no-such-option stop", ExitCode::kBadConfiguration);
  expect_program(CDPR_COMMAND, "--key /nonexistent.key stop", ExitCode::kBadConfiguration);
}

}  // namespace
}  // namespace cdpr
