// Issue 20, as an integrator meets it: no tool loses or misreports a file, and no bad file passes.
// Each test is one finding of the issue (they failed before it): writes to a full disk exit 0,
// `cdpr ident --out` onto its own --robot rewrote it in place without its comments, --log/--csv
// replaced the previous run's, a SIGKILL left a torn CSV line, experiments with 1e999 aborted
// cdpr ident, a cable id 4294967297 was cable 1, a 77 MB experiments file was read whole.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "cdpr/host/estimation/oscillation_record.hpp"
#include "program_runner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using Outcome = test::ProgramResult;

Outcome cdpr(const std::string& args) {
  return test::run_program(CDPR_CLI, args);
}
Outcome sim(const std::string& args) {
  return test::run_program(CDPR_SIM, args);
}
Outcome controller(const std::string& args) {
  return test::run_program(CDPR_WINCH_CONTROLLER, args);
}

std::string robot(const char* name) {
  return test::source_path(std::string("targets/robots/") + name + ".yaml");
}
std::string temp(const std::string& name) {
  return ::testing::TempDir() + "cdpr_files_" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

const std::string kSim = "--robot " + robot("unibo-4cable") +
                         " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 "
                         "--max-cable-speed 2 --no-lcm --quiet";
// --enable-on-start: without a command key no ENABLE can come, and the program refuses to start (0883770).
const std::string kController =
    "--lcm-url memq:// --robot " + robot("unibo-4cable") + " --rate 500 --no-realtime --enable-on-start";

// ---- nothing lost on disk ----------------------------------------------------------------------------

TEST(Files, ExperimentCsvOnAFullDiskExits1NamingTheFile) {
  const Outcome r = cdpr("experiment --robot " + robot("unibo-3cable") + " --pose 1.5 -0.4 -0.5 0 0 0 --csv /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "/dev/full")) << r.out;
  EXPECT_TRUE(contains(r.out, "No space left")) << r.out;
}

TEST(Files, JsonOnAFullStdoutExits1) {
  const Outcome r =
      cdpr("freq --robot " + robot("unibo-4cable") + " --pose 0.36 -0.82 -0.37 0 0 0.12 --json > /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "stdout")) << r.out;
}

TEST(Files, PlanAndPathCsvsOnAFullDiskExit1) {
  const Outcome p = cdpr("path --robot " + robot("unibo-4cable") +
                         " --from 0.36 -0.82 -0.37 0 0 0.12 --to 1.82 0.55 -0.37 0 0 0 --samples 5 --csv /dev/full");
  EXPECT_EQ(p.exit_code, 1) << p.out;
  EXPECT_TRUE(contains(p.out, "/dev/full")) << p.out;
}

TEST(Files, SimJsonOnAFullDiskExits1) {
  const Outcome r = sim(kSim + " --json /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "/dev/full")) << r.out;
}

TEST(Files, SimJsonOntoItsRobotIsRefused) {
  const std::string copy = temp("sim_robot.yaml");
  std::ofstream(copy) << slurp(robot("unibo-4cable"));
  const Outcome r = sim("--robot " + copy +
                        " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --no-lcm --quiet "
                        "--json " +
                        copy);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "is also --robot")) << r.out;
  EXPECT_EQ(slurp(copy), slurp(robot("unibo-4cable")));
}

TEST(Files, ControllerCsvAndLogOnAFullDiskExit1) {
  for (const char* option : {"--csv", "--log"}) {
    const Outcome r = controller(kController + " --duration 0.6 " + option + " /dev/full");
    EXPECT_EQ(r.exit_code, 1) << option << "\n" << r.out;
    EXPECT_TRUE(contains(r.out, "/dev/full")) << option << "\n" << r.out;
  }
}

TEST(Files, LogsAndCsvsAreNeverOverwrittenSilently) {
  const std::string log = temp("previous.lcmlog"), csv = temp("previous.csv");
  std::ofstream(log) << "the failed run's log";
  std::ofstream(csv) << "t_s\n0\n";
  for (const auto& [option, path] : {std::pair<std::string, std::string>{"--log", log}, {"--csv", csv}}) {
    const std::string before = slurp(path);
    for (const Outcome& r :
         {sim(kSim + " " + option + " " + path), controller(kController + " --duration 0.3 " + option + " " + path)}) {
      EXPECT_EQ(r.exit_code, 2) << option << "\n" << r.out;
      EXPECT_TRUE(contains(r.out, path + " exists")) << r.out;
      EXPECT_TRUE(contains(r.out, "--overwrite")) << r.out;
      EXPECT_EQ(slurp(path), before);
    }
    const Outcome r = sim(kSim + " " + option + " " + path + " --overwrite");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(slurp(path), before);
  }
}

// A SIGKILL in the middle of a run leaves whole CSV lines and whole LCM events, at most a second old.
TEST(Files, SigkillLeavesWholeRecordsFlushedEverySecond) {
  const std::string csv = temp("killed.csv"), log = temp("killed.lcmlog");
  std::remove(csv.c_str());
  std::remove(log.c_str());
  const Outcome r = test::run_program_with(
      CDPR_WINCH_CONTROLLER, kController + " --duration 30 --telemetry-rate 500 --csv " + csv + " --log " + log,
      [](pid_t pid) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2600));
        kill(pid, SIGKILL);
      });
  EXPECT_EQ(r.exit_code, -1) << r.out;
  const std::string text = slurp(csv);
  ASSERT_FALSE(text.empty()) << "nothing flushed in 2.6 s";
  EXPECT_EQ(text.back(), '\n') << "a torn last line";
  const host::Result<host::OscillationRecord> rec = host::parse_record_csv(text);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_GE(rec->samples(), 250) << "less than the first half second: not flushed once a second";
  // The log tool reads every event whole.
  const Outcome tool = test::run_program(
      "python3", test::source_path("tools/lcm/lcm_log.py") + " " + log + " --summary --types " + CDPR_LCM_PYTHON);
  EXPECT_EQ(tool.exit_code, 0) << tool.out;
  EXPECT_TRUE(contains(tool.out, "DRIVES")) << tool.out;
}

TEST(Files, OurReaderNamesATornLastLine) {
  const std::string csv = temp("torn.csv");
  std::string text = "t,x\n";
  for (int k = 0; k < 200; ++k) text += std::to_string(0.01 * k) + "," + std::to_string(std::sin(0.3 * k)) + "\n";
  text += "2.00,0.12";  // cut short: 0.12 of 0.1234
  std::ofstream(csv) << text;
  const Outcome r = cdpr("estimate --csv " + csv);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "line 202")) << r.out;
  EXPECT_TRUE(contains(r.out, "torn")) << r.out;
}

TEST(Files, TheLogToolNamesATornLastEvent) {
  const std::string log = temp("torn.lcmlog");
  std::remove(log.c_str());
  ASSERT_EQ(controller(kController + " --duration 0.5 --log " + log).exit_code, 0);
  const std::string whole = slurp(log);
  ASSERT_GT(whole.size(), 100u);
  std::ofstream(log, std::ios::binary) << whole.substr(0, whole.size() - 7);
  const Outcome tool = test::run_program(
      "python3", test::source_path("tools/lcm/lcm_log.py") + " " + log + " --summary --types " + CDPR_LCM_PYTHON);
  EXPECT_NE(tool.exit_code, 0) << tool.out;
  EXPECT_TRUE(contains(tool.out, "truncated")) << tool.out;
  EXPECT_TRUE(contains(tool.out, "the last event (number")) << tool.out;  // named, with its byte offset
  EXPECT_TRUE(contains(tool.out, "at byte")) << tool.out;
}

// ---- cdpr ident --out ---------------------------------------------------------------------------------

// Experiments of the robot with its centre of mass moved (cdpr freq gives the truth's lengths and
// frequencies): identifying `com` changes the file's com line, nothing else.
std::string ident_experiments(const std::string& tag) {
  const std::string truth = temp(tag + "_truth.yaml");
  std::string text = slurp(robot("unibo-4cable"));
  const std::string from = "com: [0.002, -0.002, 0.200]";
  text.replace(text.find(from), from.size(), "com: [0.012, -0.002, 0.215]");
  std::ofstream(truth) << text;
  nlohmann::json rows = nlohmann::json::array();
  for (const char* pose : {"1.0 -0.2 -0.4 0 0 0.05", "1.4 -0.5 -0.5 0 0 -0.05", "0.8 0.1 -0.3 0 0 0"}) {
    const Outcome f = cdpr("freq --robot " + truth + " --pose " + pose + " --json");
    EXPECT_EQ(f.exit_code, 0) << f.out;
    const auto j = nlohmann::json::parse(f.out.substr(f.out.find('{')));
    rows.push_back({{"cables", {"1", "2", "3", "4"}}, {"l", j["lengths"]}, {"f_exp", j["frequencies_hz"]}});
  }
  const std::string experiments = temp(tag + "_experiments.json");
  std::ofstream(experiments) << nlohmann::json{{"rows", rows}}.dump();
  return experiments;
}

TEST(Files, IdentOutOntoItsRobotNeedsForceAndKeepsTheComments) {
  const std::string experiments = ident_experiments("onto");
  const std::string file = temp("onto_robot.yaml");
  const std::string original = slurp(robot("unibo-4cable"));
  std::ofstream(file) << original;
  const std::string args = "ident --robot " + file + " --experiments " + experiments +
                           " --params com --sigma-f 0.001 " + "--prior-scale 100 --out " + file;
  const Outcome refused = cdpr(args);
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  EXPECT_TRUE(contains(refused.out, "--out " + file + " is also --robot")) << refused.out;
  EXPECT_EQ(slurp(file), original);
  const Outcome onto_experiments =
      cdpr("ident --robot " + file + " --experiments " + experiments + " --out " + experiments + " --force");
  EXPECT_EQ(onto_experiments.exit_code, 2) << onto_experiments.out;
  EXPECT_TRUE(contains(onto_experiments.out, "is also --experiments")) << onto_experiments.out;

  const Outcome r = cdpr(args + " --force");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "comments and layout kept")) << r.out;
  const std::string edited = slurp(file);
  // Every comment line is still there, and only the com line changed.
  std::istringstream a(original), b(edited);
  std::string la, lb;
  int changed = 0;
  while (std::getline(a, la) && std::getline(b, lb))
    if (la != lb) {
      ++changed;
      EXPECT_EQ(la.rfind("  com: [", 0), 0u) << la << " -> " << lb;
    }
  EXPECT_EQ(changed, 1) << edited;
  EXPECT_FALSE(std::getline(b, lb));
  // The file loads as the identified robot.
  const Outcome check = cdpr("check --robot " + file);
  EXPECT_EQ(check.exit_code, 0) << check.out;
}

TEST(Files, IdentOutSaysWhenCommentsCannotBeKept) {
  const std::string experiments = ident_experiments("nokeep");
  // The centre of mass written as quoted strings: no plain number to rewrite in place.
  const std::string file = temp("nokeep_robot.yaml");
  std::string text = "# a comment that cannot be kept\n" + slurp(robot("unibo-4cable"));
  const std::string from = "com: [0.002, -0.002, 0.200]";
  text.replace(text.find(from), from.size(), R"(com: ["0.002", "-0.002", "0.200"])");
  std::ofstream(file) << text;
  ASSERT_EQ(cdpr("check --robot " + file).exit_code, 0);
  const Outcome r = cdpr("ident --robot " + file + " --experiments " + experiments + " --params com --out " + file +
                         " --force --sigma-f 0.001 --prior-scale 100");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "are NOT kept")) << r.out;
  EXPECT_TRUE(contains(r.out, "platform.com[0] is not written as a plain number")) << r.out;
  EXPECT_EQ(cdpr("check --robot " + file).exit_code, 0);
}

// ---- files that cannot lie --------------------------------------------------------------------------

TEST(Files, BadRobotFilesOfTheIssueAreRefusedByCheckAndThePrograms) {
  struct Case {
    const char* file;
    const char* says;
  };
  for (const Case& c : {Case{"30-following-error-50.yaml", "following_error: is over 10 %"},
                        Case{"31-following-error-1e308.yaml", "following_error: is over 10 %"},
                        Case{"32-gear-ratio-1e300.yaml", "gear_ratio: must be within"},
                        Case{"33-duplicate-mass.yaml", "platform.mass: given twice (lines 6 and 7)"},
                        Case{"34-mass-1e308.yaml", "platform.mass: must be at most 10000 kg"},
                        Case{"35-pulley-1e300.yaml", "pulley.d: is more than 1000 m"}}) {
    const std::string path = test::source_path(std::string("tests/data/bad_robots/") + c.file);
    const Outcome check = cdpr("check --robot " + path);
    EXPECT_EQ(check.exit_code, 2) << c.file << "\n" << check.out;
    EXPECT_TRUE(contains(check.out, c.says)) << c.file << "\n" << check.out;
    const Outcome run = controller("--lcm-url memq:// --robot " + path + " --duration 0.2 --no-realtime");
    EXPECT_EQ(run.exit_code, 2) << c.file << "\n" << run.out;
    EXPECT_TRUE(contains(run.out, c.says)) << c.file << "\n" << run.out;
  }
}

// A misspelt key (issue 24: `cables[2].puley`) is refused once, with the nearest known key, by the
// service's check, a CLI command and both programs (cdpr check printed it twice: its own line and
// the error).
TEST(Files, AMisspeltKeyIsNamedOnceWithTheNearestKnownOne) {
  const std::string path = test::source_path("tests/data/bad_robots/42-misspelt-pulley.yaml");
  const auto count = [](const std::string& text, const std::string& what) {
    int n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  for (const Outcome& r : {cdpr("check --robot " + path), cdpr("check --robot " + path + " --json"),
                           cdpr("freq --robot " + path + " --pose 1 -0.2 -0.4 0 0 0"),
                           controller("--lcm-url memq:// --robot " + path +
                                      " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --duration 0.2 --no-realtime"),
                           sim("--robot " + path + " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --no-lcm --quiet")}) {
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_EQ(count(r.out, "cables[2].puley"), 1) << r.out;
    EXPECT_TRUE(contains(r.out, "unknown key (did you mean 'pulley'?)")) << r.out;
  }
}

std::string experiments_file(const std::string& name, const std::string& text) {
  const std::string path = temp(name);
  std::ofstream(path) << text;
  return path;
}

TEST(Files, EveryNumberErrorOfAnExperimentsFileNamesTheRow) {
  const std::string good = R"({"cables": ["1", "2", "3", "4"], "l": [1.2, 1.3, 1.4, 1.5], "f_exp": [1.0, 2.0]})";
  struct Case {
    std::string name, rows, says;
  };
  const Case cases[] = {
      {"overflow", good + R"(, {"cables": ["1", "2", "3", "4"], "l": [1e999, 1.3, 1.4, 1.5], "f_exp": [1.0]})",
       "row 2"},
      {"nan", good + R"(, )" + good + R"(, {"cables": ["1", "2"], "l": [NaN, 1.0], "f_exp": [1.0]})", "row 3"},
      {"cable_id", R"({"cables": [4294967297, 2], "l": [1.2, 1.3], "f_exp": [1.0]})",
       "cable '4294967297' is not in the robot file"},
      {"exp_range", good + R"(, {"exp": 99999999999, "cables": ["1", "2"], "l": [1.2, 1.3], "f_exp": [1.0]})",
       "row 2: \"exp\" = 99999999999 is outside"},
      {"exp_type", R"({"exp": 1.5, "cables": ["1", "2"], "l": [1.2, 1.3], "f_exp": [1.0]})",
       "row 1: \"exp\" must be an integer"},
      {"length_type", R"({"cables": ["1", "2"], "l": ["1.2", 1.3], "f_exp": [1.0]})", "row 1"},
  };
  for (const Case& c : cases) {
    const std::string path = experiments_file("bad_" + c.name + ".json", R"({"rows": [)" + c.rows + "]}");
    const Outcome r = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + path);
    EXPECT_EQ(r.exit_code, 2) << c.name << "\n" << r.out;  // never 134 (SIGABRT)
    EXPECT_TRUE(contains(r.out, c.says)) << c.name << "\n" << r.out;
  }
}

TEST(Files, AnExperimentsFileOverTheCapIsRefusedBeforeReading) {
  const std::string path = temp("huge.json");
  std::remove(path.c_str());
  {
    std::ofstream f(path);
    f << R"({"rows": [)";
  }
  ASSERT_EQ(::truncate(path.c_str(), 9 << 20), 0);  // 9 MiB (sparse: nothing to write)
  const Outcome r = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + path);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(contains(r.out, "larger than 8388608 bytes are refused")) << r.out;
  const Outcome help = cdpr("ident --help");
  EXPECT_TRUE(contains(help.out, "at most 8 MiB")) << help.out;
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cdpr
