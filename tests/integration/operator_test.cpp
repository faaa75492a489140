// Issue 42 ("fly it like an operator"), the stadium user's complaints as they met them: the move
// `cdpr tune` prints for a 5 m reposition of the stadium camera (winches good for 8 m/s and 4 m/s²)
// runs as printed in cdpr-sim and in winch-controller on the default settings, without a
// following-error fault; the drives' peak following error stays within the window and within the dry
// run's prediction.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "program_runner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using nlohmann::json;

const std::string kStadium = test::source_path("tests/data/user_robots/user-stadium-4cable.yaml");

// tune's printed cdpr-sim command for the stadium user's 5 m reposition, without the program's name.
std::string tuned_move_options() {
  const test::ProgramResult r =
      test::run_program(CDPR_CLI,
                        "tune --robot " + kStadium +
                            " --from 0 0 12 0 0 0 --to 5 0 12 0 0 0 --max-cable-speed 8 --max-cable-accel 4 --json",
                        0.0, test::Output::kStdout);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const json j = json::parse(r.out, nullptr, false);
  if (j.is_discarded() || !j["best"].is_object() || !j["best"]["sim_command"].is_string()) {
    ADD_FAILURE() << "tune printed no cdpr-sim command: " << r.out;
    return "";
  }
  const std::string command = j["best"]["sim_command"].get<std::string>();
  std::printf("tune: %s\n", command.c_str());
  const std::string program = "cdpr-sim ";
  EXPECT_EQ(command.rfind(program, 0), 0u) << command;
  EXPECT_NE(command.find(" --rate 500 "), std::string::npos) << command;  // the programs' one default rate
  return command.substr(program.size());
}

TEST(StadiumUser, TunesFiveMetreMoveRunsInTheSimulationOnTheDefaults) {
  const std::string move = tuned_move_options();
  ASSERT_FALSE(move.empty());
  const std::string path = ::testing::TempDir() + "cdpr_operator_stadium.json";
  std::remove(path.c_str());
  const test::ProgramResult r = test::run_program(CDPR_SIM, move + " --no-lcm --json " + path);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("fault"), std::string::npos) << r.out;
  std::ifstream f(path);
  const json j = json::parse(f, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j["status"], "ok") << r.out;
  ASSERT_EQ(j["moves"].size(), 1u);
  const json& m = j["moves"][0];
  EXPECT_TRUE(m["completed"].get<bool>());
  for (int i = 0; i < 4; ++i) {
    const double window = m["following_window"][i], predicted = m["following_error_predicted"][i];
    const double plant = j["peak_following_error"][i];
    std::printf("cable %d: following error in the plant's drives %.1f mm, predicted %.1f mm, window %.1f mm\n", i + 1,
                plant * 1e3, predicted * 1e3, window * 1e3);
    EXPECT_NEAR(window, 2.0 * 8.0 * 3 * 2e-3, 1e-9) << i;  // derived: twice 3 periods at 8 m/s, 500 Hz
    EXPECT_LE(plant, predicted + 1e-4) << i;               // the prediction bounds the plant (a count's margin)
    EXPECT_GT(plant, 0.5 * predicted) << i;                // and is no wild overestimate
    EXPECT_LT(predicted, window) << i;
  }
}

TEST(StadiumUser, TunesFiveMetreMoveRunsInTheWinchControllerOnTheDefaults) {
  std::string move = tuned_move_options();
  ASSERT_FALSE(move.empty());
  // The one option of the printed command winch-controller does not take (cdpr-sim's refusal threshold).
  const std::string sim_only = " --min-tension 1";
  ASSERT_NE(move.find(sim_only), std::string::npos) << move;
  move.erase(move.find(sim_only), sim_only.size());
  const test::ProgramResult r =
      test::run_program(CDPR_WINCH_CONTROLLER, move + " --no-lcm --enable-on-start --no-realtime --duration 5");
  std::printf("%s\n", r.out.c_str());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("fault"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("move complete"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace cdpr
