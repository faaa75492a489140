// The winch-controller program as an operator runs it: a planned move on the simulated drives,
// SIGINT, a refused move, an interface that cannot be opened.
#include <gtest/gtest.h>

#include <thread>

#include <csignal>

#include <chrono>

#include <cstdio>

#include <cmath>
#include <fstream>
#include <iterator>

#include <string>

#include "program_runner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using Result = test::ProgramResult;

Result run(const std::string& args, double interrupt_after_s = 0.0) {
  // The drives are enabled at start here (no ENABLE command in these runs); tests/lcm/restart_test.sh
  // runs without it.
  return test::run_program(CDPR_WINCH_CONTROLLER, args + " --enable-on-start", interrupt_after_s);
}

// memq: the telemetry runs in process (no network needed), as it does over UDP.
const std::string kRobot = "--lcm-url memq:// --robot " + test::source_path("targets/robots/unibo-4cable.yaml");
const std::string kMove = " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0";

TEST(WinchController, ExecutesAPlannedMoveAndStopsCleanly) {
  const Result r = run(kRobot + kMove + " --duration 3.5 --rate 500 --no-realtime");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (const char* line : {"bus: in-process loopback", "master: idle -> booting", "master: enabling -> operational",
                           "move started", "move complete", "disabling the drives", "stopped cleanly"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
}

TEST(WinchController, SigintDisablesTheDrives) {
  const Result r = run(kRobot + " --rate 500", 0.8);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("signal: disabling the drives"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stopped cleanly"), std::string::npos) << r.out;
  // It says whether real-time scheduling was granted.
  EXPECT_NE(r.out.find("real time:"), std::string::npos) << r.out;
}

TEST(WinchController, RefusesAMoveBeforeAnyMotion) {
  const Result r = run(kRobot + kMove + " --max-cable-speed 0.5 --no-realtime");
  EXPECT_EQ(r.exit_code, 2);
  // The first cable to exceed the limit, the limit and the time.
  EXPECT_NE(r.out.find("refused before any motion: cable"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("over the winch limit of 0.500 m/s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" at t = "), std::string::npos) << r.out;
  const Result std_t = run(kRobot + kMove + " --T 0.8 --no-realtime");
  EXPECT_EQ(std_t.exit_code, 2) << std_t.out;
  EXPECT_NE(std_t.out.find("refused"), std::string::npos) << std_t.out;
}

// The user's command of issue 7: the option must act. Refused before motion, non-zero, naming the
// cable and the acceleration.
TEST(WinchController, MaxCableAccelActs) {
  const Result r = run(kRobot + kMove + " --duration 4 --max-cable-accel 0.01 --no-realtime");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("refused before any motion: cable"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("m/s^2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("over the winch limit of 0.010 m/s^2 (--max-cable-accel"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("move started"), std::string::npos) << r.out;  // nothing moved
  // Without the option the same move runs.
  const Result ok = run(kRobot + kMove + " --duration 4 --no-realtime");
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
}

// Tensions are judged on the robot file's elastic cables (EA 1e5 N by default); --rigid-cables
// judges them with the paper's rigid model: the planned line says which, and the minimum differs.
TEST(WinchController, RigidCablesActs) {
  const Result elastic = run(kRobot + kMove + " --duration 0.1 --no-realtime");
  const Result rigid = run(kRobot + kMove + " --duration 0.1 --no-realtime --rigid-cables");
  EXPECT_EQ(elastic.exit_code, 0) << elastic.out;
  EXPECT_EQ(rigid.exit_code, 0) << rigid.out;
  // (500 Hz: the elastic minimum is on cable 4, the rigid one on cable 2, as at 1 kHz.)
  EXPECT_NE(elastic.out.find(" N (cable 4, elastic cables)"), std::string::npos) << elastic.out;
  EXPECT_NE(rigid.out.find("lowest tension 11.5"), std::string::npos) << rigid.out;
  EXPECT_NE(rigid.out.find(" N (cable 2, rigid cables)"), std::string::npos) << rigid.out;
}

// A robot file without winch entries: simulated drives run on the defaults (said), real ones are refused.
TEST(WinchController, WithoutWinchEntriesOnlySimulatedDrives) {
  const std::string file =
      "--lcm-url memq:// --robot " + test::source_path("tests/data/robot_without_winch_entry.yaml");
  const Result sim = run(file + " --duration 0.2 --no-realtime");
  EXPECT_EQ(sim.exit_code, 0) << sim.out;
  EXPECT_NE(sim.out.find("the simulated drives use the defaults"), std::string::npos) << sim.out;
  const Result real = run(file + " --can vcan0 --no-realtime");
  EXPECT_EQ(real.exit_code, 2) << real.out;
  EXPECT_NE(real.out.find("real drives need them"), std::string::npos) << real.out;
}

// --torque maps the drives' 0x6077 into TPDO1: 2 bytes more per drive in the bus load, and the
// summary gives each drive's last value.
TEST(WinchController, TorqueIsMappedAndCounted) {
  const Result plain = run(kRobot + " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --duration 0.3 --no-realtime");
  const Result torque = run(kRobot + " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --duration 0.3 --no-realtime --torque");
  EXPECT_EQ(plain.exit_code, 0) << plain.out;
  EXPECT_EQ(torque.exit_code, 0) << torque.out;
  EXPECT_NE(plain.out.find("bus load 45.4%"), std::string::npos) << plain.out;
  EXPECT_NE(torque.out.find("bus load 49.4%"), std::string::npos) << torque.out;
  EXPECT_EQ(plain.out.find("torque actual"), std::string::npos) << plain.out;
  EXPECT_NE(torque.out.find("drive 4 (cable 4): torque actual"), std::string::npos) << torque.out;
}

// At the end, a line per drive (final length and counts, peak following error); --csv writes the
// drives at the telemetry rate (here every cycle), from the publisher thread.
TEST(WinchController, SummarisesEachDriveAndWritesTheCycleCsv) {
  const std::string csv = testing::TempDir() + "winch_controller_cycle.csv";
  std::remove(csv.c_str());
  const Result r = run(kRobot + kMove + " --duration 3 --rate 500 --telemetry-rate 500 --no-realtime --csv " + csv);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (const char* line :
       {"drive 1 (cable 1, node 1): final length", "drive 4 (cable 4, node 4): final length", "peak following error"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  std::ifstream in(csv);
  std::string header, row;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header.rfind("t_s,state,phase,length_cmd_1,target_counts_1,actual_counts_1,following_error_counts_1", 0),
            0u)
      << header;
  int rows = 0;
  while (std::getline(in, row)) ++rows;
  // 3 s at 500 Hz, and the stop after it: a row per cycle run. A loaded host's stalls (~100 ms, a
  // CPU quota) make the runner drop the periods it missed (said in the summary): they have no row.
  const std::size_t at = r.out.find(" periods dropped after stalls");
  ASSERT_NE(at, std::string::npos) << r.out;
  std::size_t from = r.out.rfind(' ', at - 1);
  const int dropped = std::stoi(r.out.substr(from + 1, at - from - 1));
  EXPECT_GT(rows + dropped, 1400) << rows << " rows, " << dropped << " periods dropped";
  EXPECT_GT(rows, 1000);
}

// The user's 20-bit robot (1 048 576 counts per turn, gear 10) faulted on following error 0.14 s into
// a gentle move when the window was 20 000 counts (0.3 mm there); in metres it runs, and the summary
// reports a peak following error of about a millimetre while enabled.
TEST(WinchController, AHighResolutionEncoderRunsAGentleMove) {
  const std::string file =
      "--lcm-url memq:// --robot " + test::source_path("tests/data/user_robots/user-3cable-b-20bit.yaml");
  const Result r = run(file + " --from 0.2 -0.5 0.8 0 0 0 --to 0.3 -0.4 0.9 0 0 0 --duration 4 --no-realtime");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("following error,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 moves completed"), std::string::npos) << r.out;
  for (size_t at = r.out.find("peak following error "); at != std::string::npos;
       at = r.out.find("peak following error ", at + 1))
    EXPECT_LT(std::stod(r.out.substr(at + 21)), 5.0) << r.out.substr(at, 60);  // mm
}

// A stall of the whole program mid-move (SIGSTOP for 0.12 s, as a machine that stops scheduling it;
// shorter than the 0.2 s heartbeat supervision, which rightly faults on a longer one):
// afterwards the loop starts again from now instead of running the missed periods back to back,
// whose SYNCs would come faster than the drives interpolate and run the following error past its
// window; the move completes later, and the summary counts the dropped periods.
TEST(WinchController, AStallDropsPeriodsInsteadOfBursting) {
  const Result r = test::run_program_with(
      CDPR_WINCH_CONTROLLER, kRobot + kMove + " --duration 4.5 --no-realtime --enable-on-start", [](pid_t pid) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1100));
        kill(pid, SIGSTOP);
        std::this_thread::sleep_for(std::chrono::milliseconds(120));
        kill(pid, SIGCONT);
      });
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("following error,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 moves completed"), std::string::npos) << r.out;
  const size_t at = r.out.find(" late, ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GE(std::stoi(r.out.substr(at + 7)), 40) << r.out;  // 0.12 s at 500 Hz: about 60 periods dropped
}

// The simulated drives' own limits are settings: a drive that can do only 0.3 m/s falls behind a
// 1.4 m/s move and the master faults on the following error, naming the cable.
TEST(WinchController, SimulatedDriveSpeedLimitActs) {
  const Result r = run(kRobot + kMove + " --duration 3 --no-realtime --drive-max-speed 0.3");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("fault: following error (cable"), std::string::npos) << r.out;
}

TEST(WinchController, RunsAListOfGoalsInSequence) {
  // Two moves of 2.4 s and their 1 s holds take about 7 s of control cycles; 10 s leaves room for late
  // cycles on a loaded machine (the move clock is the step count: a late cycle slows the move).
  const Result r =
      run(kRobot + kMove + " --to 0.36 -0.82 -0.37 -0.35 0.51 0.12 --duration 10 --rate 500 --no-realtime");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("move 2 planned"), std::string::npos) << r.out;
  size_t completed = 0;
  for (size_t at = r.out.find("move complete"); at != std::string::npos; at = r.out.find("move complete", at + 1))
    ++completed;
  EXPECT_EQ(completed, 2u) << r.out;
  EXPECT_NE(r.out.find("2 moves completed (2 given, 0 by command)"), std::string::npos) << r.out;
  // A goal of the wrong size is refused.
  const Result bad = run(kRobot + " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1 2 3 4 5 6 7 --no-realtime");
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
}

TEST(WinchController, AStopDuringAMoveIsReportedAsThat) {
  const Result r = run(kRobot + kMove + " --rate 500 --no-realtime", 1.0);  // SIGINT mid-move
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("signal: stopping the move along its path first"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shaped stop along the path"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("signal: disabling the drives"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("fault"), std::string::npos) << r.out;
}

TEST(WinchController, RefusesABusOverItsBudgetAndOffersPacking) {
  const Result r = run(kRobot + " --rate 900 --duration 1 --no-realtime");  // plain 81 %, packed 64 %
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("would fit"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--packed"), std::string::npos) << r.out;
  const Result packed = run(kRobot + " --rate 800 --packed --duration 1 --no-realtime");
  EXPECT_EQ(packed.exit_code, 0) << packed.out;
  EXPECT_NE(packed.out.find("(packed)"), std::string::npos) << packed.out;
  EXPECT_NE(packed.out.find("enabling -> operational"), std::string::npos) << packed.out;
}

// At 1 kHz packing itself is just over the budget (71.2 %): the refusal still names --packed, its load
// and the rate that fits with it (it named only the plain 775 Hz).
TEST(WinchController, ARefusalNamesPackingAndItsRateWhenPackingAloneIsNotEnough) {
  const Result r = run(kRobot + " --rate 1000 --duration 1 --no-realtime");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("Hz would fit"), std::string::npos) << r.out;
  const size_t packed = r.out.find("--packed loads it to ");
  ASSERT_NE(packed, std::string::npos) << r.out;
  const double load = std::stod(r.out.substr(packed + 21));
  EXPECT_GT(load, 70.0) << r.out;
  const size_t up_to = r.out.find("fits up to ", packed);
  ASSERT_NE(up_to, std::string::npos) << r.out;
  const int fits = std::stoi(r.out.substr(up_to + 11));
  EXPECT_GT(fits, 900) << r.out;
  EXPECT_LT(fits, 1000) << r.out;
  // The rate it names runs, packed.
  const Result ok = run(kRobot + " --packed --rate " + std::to_string(fits) + " --duration 1 --no-realtime");
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find("(packed)"), std::string::npos) << ok.out;
}

// --controlled, as cdpr-sim and cdpr plan take it: the goal's held coordinates (the move is planned
// with e1 held; cdpr-sim's test runs it through the plant); refused when they are not n distinct ones.
TEST(WinchController, TakesTheControlledCoordinates) {
  const Result held = run(kRobot +
                          " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 0.8 -0.5 -0.37 -0.2 0 0 --controlled x y z e1 "
                          "--duration 0.5 --rate 500 --no-realtime");
  EXPECT_NE(held.exit_code, 2) << held.out;  // not refused (a loaded host's stall may fault a real-time run: 1)
  EXPECT_NE(held.out.find("move 1 planned"), std::string::npos) << held.out;
  EXPECT_EQ(held.out.find("warning: --to: e1"), std::string::npos) << held.out;
  const Result bad = run(kRobot + kMove + " --controlled x y z e7 --duration 1 --no-realtime");
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--controlled: unknown coordinate 'e7'"), std::string::npos) << bad.out;
}

TEST(WinchController, ReportsAnInterfaceItCannotOpen) {
  const Result r = run(kRobot + " --can cdpr-no-such-can0 --duration 1 --no-realtime");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("error:"), std::string::npos) << r.out;
}

// Both programs take their period from one function: at any --rate the same (cdpr-sim used to round
// 1e6 / rate, winch-controller to truncate it: 1667 us against 1666 us at 600 Hz).
TEST(WinchController, HasTheSimulationsPeriodAtAnyRate) {
  const std::string robot = test::source_path("targets/robots/unibo-4cable.yaml");
  for (const char* rate : {"600", "700", "1500", "3000"}) {
    // A fast bus so that the load check accepts every rate.
    const Result w =
        run("--robot " + robot + " --no-lcm --quiet --no-realtime --duration 0.02 --bitrate 8000000 --rate " + rate);
    ASSERT_EQ(w.exit_code, 0) << w.out;
    const size_t at = w.out.find("control period ");
    ASSERT_NE(at, std::string::npos) << w.out;
    const long winch_us = std::stol(w.out.substr(at + 15));
    const std::string json = testing::TempDir() + "period.json";
    const Result s = test::run_program(CDPR_SIM, "--robot " + robot +
                                                     " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --no-lcm --quiet "
                                                     "--json " +
                                                     json + " --rate " + rate);
    ASSERT_EQ(s.exit_code, 0) << s.out;
    std::ifstream in(json);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t p = text.find("\"period_us\": ");
    ASSERT_NE(p, std::string::npos) << text;
    const long sim_us = std::stol(text.substr(p + 13));
    EXPECT_EQ(winch_us, sim_us) << rate << " Hz";
    EXPECT_EQ(winch_us, std::lround(1e6 / std::stod(rate))) << rate << " Hz";
  }
}

}  // namespace
}  // namespace cdpr
