// cdpr-sim as a person runs it: the paper's Section VI through the controller, the simulated drives
// and the elastic plant (the main job's claims, from the program's JSON), a repeatable log, every
// option acting, and bad options or plant settings refused before anything moves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "program_runner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using nlohmann::json;

const std::string kRobot = "--robot " + test::source_path("targets/robots/unibo-4cable.yaml");
const std::string kFrom = " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12";
const std::string kMove = kFrom + " --to 1.82 0.55 -0.37 0.38 -0.25 0";
// The paper's winches are fast enough for STD_T (1.5 s); the shipped default limit (1 m/s) is not. At
// the paper's 1 kHz (the programs default to 500 Hz): the figures below were measured there.
const std::string kAtRate = kRobot + kMove + " --max-cable-speed 2 --no-lcm --quiet";
const std::string kBase = kAtRate + " --rate 1000";

// A path of its own for this run: the programs refuse to overwrite a --log or --csv unasked, and a
// previous run's file must not make this one fail.
std::string temp_path(const std::string& name) {
  const std::string path = ::testing::TempDir() + "cdpr_sim_" + name;
  std::remove(path.c_str());
  return path;
}

test::ProgramResult sim(const std::string& args) {
  return test::run_program(CDPR_SIM, args);
}

// Runs and returns the JSON summary (empty when the program wrote none).
json sim_json(const std::string& args, int expected_exit = 0) {
  const std::string path = temp_path("summary.json");
  std::remove(path.c_str());
  const test::ProgramResult r = sim(args + " --json " + path);
  EXPECT_EQ(r.exit_code, expected_exit) << args << "\n" << r.out;
  std::ifstream f(path);
  if (!f) return json();
  return json::parse(f, nullptr, false);
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

double max_of(const json& a) {
  double m = 0.0;
  for (const auto& v : a) m = std::max(m, v.get<double>());
  return m;
}

// Section VI in the loop. The planner judges tensions on the plant's elastic cables (EA 1e5 N): it
// accepts STD_T-IS, which stays taut in the plant, and refuses STD_{T+dT} (cable 4, at the end of the
// deceleration), which the rigid prediction accepted (3.85 N) and the plant shows going slack; the
// elastic prediction is within 1 N of the plant's minima. Forced, the long trapezoid leaves a residual
// (peak |free coordinate - goal| after arrival, every tool's definition) over 3x the shaped law's, both
// within 15 % of the generator's (IS: e1 0.0130 / 0.0118 rad, e2 0.0103 / 0.0095: the elastic plant
// comes to rest a little off the rigid goal, which the peak about the goal counts; half the
// peak-to-peak, which does not, agreed within 10 %). STD_T slackens cables 2 and 4.
TEST(CdprSim, SectionSixThroughThePlant) {
  const json is = sim_json(kBase + " --law is");
  ASSERT_TRUE(is.is_object());
  EXPECT_EQ(is["status"], "ok");
  const json& m_is = is["moves"][0];
  EXPECT_EQ(m_is["residual_definition"], "peak |free coordinate - its goal value| after arrival");
  EXPECT_EQ(m_is["source"], "options");
  EXPECT_TRUE(m_is["completed"].get<bool>());
  EXPECT_TRUE(m_is["slack_events"].empty());
  EXPECT_EQ(m_is["prediction"], "elastic");
  for (int i = 0; i < 4; ++i) {
    const double plant = m_is["min_tension_plant"][i], predicted = m_is["min_tension_predicted"][i];
    EXPECT_GT(plant, 1.0) << "cable " << i + 1 << ": an accepted move stays above --min-tension in the plant";
    EXPECT_NEAR(predicted, plant, 1.0) << "cable " << i + 1;
  }

  const test::ProgramResult long_refused = sim(kBase + " --law std-long");
  EXPECT_EQ(long_refused.exit_code, 2);
  EXPECT_NE(long_refused.out.find("refused before any motion: cable 4 would drop to -6.00 N at t = 2.407 s"),
            std::string::npos)
      << long_refused.out;
  const json rigid = sim_json(kBase + " --law std-long --rigid-prediction");  // what the rigid model accepts
  ASSERT_TRUE(rigid.is_object());
  EXPECT_EQ(rigid["moves"][0]["prediction"], "rigid");
  EXPECT_NEAR(rigid["moves"][0]["min_tension_predicted"][3].get<double>(), 3.85, 0.01);
  EXPECT_GT(rigid["moves"][0]["slack_time"][3].get<double>(), 0.005) << "s: cable 4 goes slack in the plant";

  const json longer = sim_json(kBase + " --law std-long --force");
  ASSERT_TRUE(longer.is_object());
  const json& m_long = longer["moves"][0];
  for (int k = 0; k < 2; ++k) {
    const double plant_is = m_is["residual_plant"][k], predicted_is = m_is["residual_predicted"][k];
    const double plant_long = m_long["residual_plant"][k], predicted_long = m_long["residual_predicted"][k];
    EXPECT_NEAR(plant_is / predicted_is, 1.0, 0.15) << "free coordinate " << k;
    EXPECT_NEAR(plant_long / predicted_long, 1.0, 0.15) << "free coordinate " << k;
    EXPECT_GT(plant_long, 3.0 * plant_is) << "free coordinate " << k;
    EXPECT_LT(plant_is, 0.014) << "rad";
  }
  EXPECT_GT(m_long["slack_time"][3].get<double>(), 0.005);
  EXPECT_LT(max_of(m_long["slack_time"]), 0.05) << "s";

  const test::ProgramResult refused = sim(kBase + " --law std");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.out.find("refused before any motion: cable 2 would drop to -34.99 N"), std::string::npos)
      << refused.out;
  EXPECT_NE(refused.out.find("--force runs it anyway"), std::string::npos) << refused.out;

  const json forced = sim_json(kBase + " --law std --force");
  ASSERT_TRUE(forced.is_object());
  EXPECT_EQ(forced["status"], "slack");
  const json& slack = forced["moves"][0]["slack_time"];
  EXPECT_GT(slack[1].get<double>(), 1.0);  // cable 2
  EXPECT_GT(slack[3].get<double>(), 1.0);  // cable 4
  EXPECT_EQ(slack[2].get<double>(), 0.0);  // cable 3 stays taut
  EXPECT_TRUE(forced["moves"][0]["forced"].get<bool>());
}

// --plant-robot: the plant and the drives are another robot than the controller's. The same robot
// given twice changes nothing, bit for bit; a robot whose CoM is 1 cm higher and whose cable 1
// encoder zero is 3 mm off changes what the plant does and not what the model predicts, and every
// number says which robot it comes from.
TEST(CdprSim, APlantRobotShowsInThePlantAndNotInThePrediction) {
  const std::string nominal_file = test::source_path("targets/robots/unibo-4cable.yaml");
  const json nominal = sim_json(kBase + " --law is");
  ASSERT_TRUE(nominal.is_object());
  EXPECT_EQ(nominal["robot"], "unibo-4cable");
  EXPECT_EQ(nominal["plant_robot"], "unibo-4cable");
  const json same = sim_json(kBase + " --law is --plant-robot " + nominal_file);
  ASSERT_TRUE(same.is_object());
  EXPECT_EQ(same["moves"][0]["residual_plant"], nominal["moves"][0]["residual_plant"]);
  EXPECT_EQ(same["moves"][0]["min_tension_plant"], nominal["moves"][0]["min_tension_plant"]);

  std::string text = read_file(nominal_file);
  const auto replace = [&text](const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("name: unibo-4cable", "name: unibo-4cable-true");
  replace("com: [0.002, -0.002, 0.200]", "com: [0.002, -0.002, 0.210]");
  replace("sign: 1, length_offset: 0.0}", "sign: 1, length_offset: 0.003}");  // cable 1's encoder zero
  const std::string true_file = temp_path("true-robot.yaml");
  std::ofstream(true_file) << text;
  const test::ProgramResult shown =
      sim(kRobot + kMove + " --max-cable-speed 2 --no-lcm --law is --plant-robot " + true_file);
  EXPECT_EQ(shown.exit_code, 0) << shown.out;
  EXPECT_NE(shown.out.find("plant and drives: unibo-4cable-true (" + true_file + ")"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("; plant (unibo-4cable-true)"), std::string::npos) << shown.out;
  const json off = sim_json(kBase + " --law is --plant-robot " + true_file);
  ASSERT_TRUE(off.is_object());
  EXPECT_EQ(off["robot"], "unibo-4cable");
  EXPECT_EQ(off["plant_robot"], "unibo-4cable-true");
  EXPECT_EQ(off["plant_robot_file"], true_file);
  const json &m_off = off["moves"][0], &m_nominal = nominal["moves"][0];
  EXPECT_EQ(m_off["residual_predicted"], m_nominal["residual_predicted"]) << "the model did not change";
  EXPECT_EQ(m_off["min_tension_predicted"], m_nominal["min_tension_predicted"]);
  double residual_change = 0.0, tension_change = 0.0;
  for (int k = 0; k < 2; ++k)
    residual_change = std::max(residual_change, std::abs(m_off["residual_plant"][k].get<double>() -
                                                         m_nominal["residual_plant"][k].get<double>()));
  for (int i = 0; i < 4; ++i)
    tension_change = std::max(tension_change, std::abs(m_off["min_tension_plant"][i].get<double>() -
                                                       m_nominal["min_tension_plant"][i].get<double>()));
  EXPECT_GT(residual_change, 1e-3) << "rad: the plant's platform is not the model's";
  EXPECT_GT(tension_change, 0.1) << "N";

  // Not the same drives: refused before anything moves, saying why.
  const test::ProgramResult other =
      sim(kBase + " --law is --plant-robot " + test::source_path("targets/robots/unibo-3cable.yaml"));
  EXPECT_EQ(other.exit_code, 2) << other.out;
  EXPECT_NE(other.out.find("the plant's robot has 3 cables, the controller's 4"), std::string::npos) << other.out;
}

// --torque: the master maps each drive's 0x6077 into TPDO1 and the summary has what it last read:
// the motor torque holding the plant's tension (2 N m rated, 0.02 m drums: 10 per mille per N).
TEST(CdprSim, TorqueIsReadFromTheDrives) {
  const json with = sim_json(kBase + " --law is --torque");
  ASSERT_TRUE(with.is_object());
  ASSERT_TRUE(with.contains("torque_permille"));
  ASSERT_EQ(with["torque_permille"].size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const int t = with["torque_permille"][i];
    EXPECT_GT(t, 10 * with["moves"][0]["min_tension_plant"][i].get<double>() - 20) << "cable " << i + 1;
  }
  const json without = sim_json(kBase + " --law is");
  ASSERT_TRUE(without.is_object());
  EXPECT_FALSE(without.contains("torque_permille"));
}

// A goal where the platform already is: nothing to do, skipped and said (not a 2.4 s move).
TEST(CdprSim, AGoalWhereThePlatformIsIsNothingToDo) {
  const test::ProgramResult r = sim(kRobot +
                                    " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 0.36 -0.82 -0.37 -0.35 0.51 0.12"
                                    " --no-lcm --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("goal 1: nothing to do"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("move 1 ("), std::string::npos) << r.out;
}

// One event of an LCM log file (28-byte big-endian header, the channel, the data).
struct LogEvent {
  std::string channel, data;
  std::uint64_t utime = 0;
};
std::vector<LogEvent> log_events(const std::string& bytes) {
  std::vector<LogEvent> out;
  const auto be = [&](std::size_t at, int n) {
    std::uint64_t v = 0;
    for (int k = 0; k < n; ++k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
    return v;
  };
  for (std::size_t i = 0; i + 28 <= bytes.size();) {
    const std::size_t cl = be(i + 20, 4), dl = be(i + 24, 4);
    if (i + 28 + cl + dl > bytes.size()) break;
    out.push_back({bytes.substr(i + 28, cl), bytes.substr(i + 28 + cl, dl), be(i + 12, 8)});
    i += 28 + cl + dl;
  }
  return out;
}

// The simulation is deterministic: the same options give the same log (stamped with simulated
// time, the publisher never drops when it is not paced), message for message and byte for byte
// but where a run must differ: the signed messages (EVENTS, PLAN, NONCE) end with the run's random
// id, their sequence, the command nonce (random at every start, so that no command outlives a
// restart) and the signature over them. Those four are compared as what they must be: the same
// sequence, a different run.
TEST(CdprSim, LogIsRepeatable) {
  const std::string a = temp_path("a.lcm"), b = temp_path("b.lcm");
  ASSERT_EQ(sim(kBase + " --log " + a).exit_code, 0);
  ASSERT_EQ(sim(kBase + " --log " + b).exit_code, 0);
  const std::string la = read_file(a), lb = read_file(b);
  EXPECT_GT(la.size(), 100000u);
  EXPECT_NE(la.find("CDPR_SIM_PLANT"), std::string::npos);
  const std::vector<LogEvent> ea = log_events(la), eb = log_events(lb);
  ASSERT_EQ(ea.size(), eb.size());
  constexpr std::size_t kSignedTail = 8 + 8 + 8 + 64;  // run, sequence, nonce, signature
  int signed_messages = 0;
  for (std::size_t k = 0; k < ea.size(); ++k) {
    const LogEvent &x = ea[k], &y = eb[k];
    ASSERT_EQ(x.channel, y.channel) << "event " << k;
    ASSERT_EQ(x.utime, y.utime) << "event " << k;
    ASSERT_EQ(x.data.size(), y.data.size()) << x.channel << " event " << k;
    const bool is_signed =
        x.channel == "CDPR_SIM_EVENTS" || x.channel == "CDPR_SIM_PLAN" || x.channel == "CDPR_SIM_NONCE";
    if (!is_signed) {
      EXPECT_TRUE(x.data == y.data) << x.channel << " event " << k << " differs";
      continue;
    }
    ++signed_messages;
    ASSERT_GT(x.data.size(), kSignedTail);
    const std::size_t body = x.data.size() - kSignedTail;
    EXPECT_TRUE(x.data.compare(0, body, y.data, 0, body) == 0)
        << x.channel << " event " << k << ": its content differs";
    EXPECT_EQ(x.data.substr(body + 8, 8), y.data.substr(body + 8, 8)) << "the sequence of " << x.channel << " " << k;
    EXPECT_NE(x.data.substr(body, 8), y.data.substr(body, 8)) << "two runs with one run id";
  }
  EXPECT_GT(signed_messages, 0);
}

// Options act: each changes what the summary reports.
TEST(CdprSim, OptionsAct) {
  const json base = sim_json(kBase);
  ASSERT_TRUE(base.is_object());
  EXPECT_EQ(base["plant"]["ea"], 1e5);
  EXPECT_NEAR(base["plant"]["step"].get<double>(), 1e-3, 1e-12);

  // (Steel-like cables on the prototype's 4096-count winches: a count is 31 um, 220 N; the planner
  // refuses the move for it, --force runs it.)
  const json stiff = sim_json(kBase + " --ea 1e7 --cable-damping 0.2 --platform-damping 1.5 0.05 --force");
  EXPECT_EQ(stiff["plant"]["ea"], 1e7);
  EXPECT_EQ(stiff["plant"]["cable_damping"], 0.2);
  EXPECT_EQ(stiff["plant"]["linear_damping"], 1.5);
  EXPECT_EQ(stiff["plant"]["angular_damping"], 0.05);
  EXPECT_GT(stiff["plant"]["omega_max"].get<double>(), 5.0 * base["plant"]["omega_max"].get<double>());
  EXPECT_GT(stiff["plant"]["substeps"].get<int>(), 1);  // the RK4 step follows the stiffest mode

  const json fast = sim_json(kAtRate + " --rate 2000");
  EXPECT_NEAR(fast["plant"]["step"].get<double>() * fast["plant"]["substeps"].get<int>(), 5e-4, 1e-12);

  // A run cut short stops the move along its path (the stop takes its own time), and says so.
  const json short_run = sim_json(kBase + " --duration 1.0");
  EXPECT_GT(short_run["simulated_s"].get<double>(), 1.0);
  EXPECT_LT(short_run["simulated_s"].get<double>(), base["simulated_s"].get<double>());
  EXPECT_FALSE(short_run["moves"][0]["completed"].get<bool>());
  EXPECT_NEAR(short_run["moves"][0]["stopped_at"].get<double>(), 1.0 - 0.033, 0.01);  // bring-up took 33 ms
  EXPECT_TRUE(base["moves"][0]["stopped_at"].is_null());

  const json held = sim_json(kBase + " --hold 3.5");
  EXPECT_NEAR(held["simulated_s"].get<double>() - base["simulated_s"].get<double>(), 1.5, 0.01);

  const json slower = sim_json(kBase + " --T 3.0 --alpha 0.3");
  EXPECT_GT(slower["moves"][0]["duration"].get<double>(), base["moves"][0]["duration"].get<double>() + 0.5);

  const json smooth = sim_json(kBase + " --jerk-time 0.1");
  EXPECT_NEAR(smooth["moves"][0]["duration"].get<double>(), base["moves"][0]["duration"].get<double>() + 0.1, 1e-9);

  // --damping designs the shapers for a damped mode (as cdpr plan --damping): another band shaper.
  const json band = sim_json(kBase + " --shaper band --tolerance 0.1 --force");
  const json damped = sim_json(kBase + " --shaper band --tolerance 0.1 --damping 0.1 --force");
  ASSERT_FALSE(band.is_null());
  ASSERT_FALSE(damped.is_null());
  EXPECT_GT(std::fabs(damped["moves"][0]["duration"].get<double>() - band["moves"][0]["duration"].get<double>()), 1e-3);
  EXPECT_NE(sim(kBase + " --damping 0.95").exit_code, 0);  // beyond the shapers' design range

  const json zv = sim_json(kBase + " --shaper zv --force");  // its cable 2 dips below 1 N on elastic cables
  EXPECT_LT(zv["moves"][0]["duration"].get<double>(), base["moves"][0]["duration"].get<double>());

  // --csv: the drives at the telemetry rate (100 Hz over 4.4 s simulated).
  const std::string csv = temp_path("sim_drives.csv");
  ASSERT_EQ(sim(kBase + " --csv " + csv).exit_code, 0);
  {
    std::ifstream in(csv);
    std::string line;
    int rows = -1;
    while (std::getline(in, line)) ++rows;
    EXPECT_GT(rows, 400);
  }

  // Telemetry at 50 Hz halves SETPOINT, DRIVES and PLANT.
  const json sparse = sim_json(kBase + " --telemetry-rate 50");
  const double all = base["telemetry"]["published"].get<double>(),
               fewer = sparse["telemetry"]["published"].get<double>();
  EXPECT_LT(fewer, 0.6 * all);

  // --min-tension 15 N refuses the shaped move (its predicted minimum is 8.07 N on cable 4 with the
  // elastic cables, 11.51 N on cable 2 with rigid ones: --rigid-prediction acts).
  const test::ProgramResult picky = sim(kBase + " --min-tension 15");
  EXPECT_EQ(picky.exit_code, 2);
  EXPECT_NE(picky.out.find("cable 4 would drop to 8.07 N"), std::string::npos) << picky.out;
  const test::ProgramResult picky_rigid = sim(kBase + " --min-tension 15 --rigid-prediction");
  EXPECT_EQ(picky_rigid.exit_code, 2);
  EXPECT_NE(picky_rigid.out.find("cable 2 would drop to 11.51 N"), std::string::npos) << picky_rigid.out;
  // Winch limits refuse before anything moves, naming the option.
  const test::ProgramResult slow = sim(kRobot + kMove + " --no-lcm --quiet --max-cable-speed 0.3");
  EXPECT_EQ(slow.exit_code, 2);
  EXPECT_NE(slow.out.find("--max-cable-speed"), std::string::npos) << slow.out;
  const test::ProgramResult gentle = sim(kBase + " --max-cable-accel 0.5");
  EXPECT_EQ(gentle.exit_code, 2);
  EXPECT_NE(gentle.out.find("--max-cable-accel"), std::string::npos) << gentle.out;

  // The drives' own speed limit below what the move needs: the controller sees its following error
  // grow and faults (exit 1), the drives disabled.
  const test::ProgramResult lagging = sim(kRobot + kMove + " --no-lcm --max-cable-speed 2 --drive-max-speed 0.2");
  EXPECT_EQ(lagging.exit_code, 1) << lagging.out;
  EXPECT_NE(lagging.out.find("following error"), std::string::npos) << lagging.out;

  // The channel prefix names the log's channels.
  const std::string log = temp_path("prefix.lcm");
  ASSERT_EQ(sim(kBase + " --duration 0.5 --prefix LAB_ --log " + log).exit_code, 0);
  const std::string bytes = read_file(log);
  EXPECT_NE(bytes.find("LAB_PLANT"), std::string::npos);
  EXPECT_EQ(bytes.find("CDPR_SIM_"), std::string::npos);

  // --realtime paces to the wall clock; without it the simulation runs as fast as it can.
  const json paced = sim_json(kRobot + kFrom + " --no-lcm --quiet --duration 0.5 --realtime");
  EXPECT_GE(paced["wall_s"].get<double>(), 0.48);
  EXPECT_GT(base["speed"].get<double>(), 10.0);

  // Without --quiet the events are printed as they happen, with their simulated time.
  const test::ProgramResult loud = sim(kRobot + kMove + " --no-lcm --max-cable-speed 2");
  EXPECT_NE(loud.out.find("] move started"), std::string::npos) << loud.out;
  EXPECT_EQ(sim(kBase).out.find("] move started"), std::string::npos);
}

// Goals over LCM, as a person sends them (cdpr-command, between processes, in a private network
// namespace): each command's answer is printed (a STOP and a SHUTDOWN were "no answer", exit 1,
// although carried out), and the summary's --json lists the moves that came over LCM (it printed
// `moves: []`): the first stopped along its path, the second run to its goal.
TEST(CdprSim, MovesOverLcmAreAnsweredAndInTheSummary) {
  if (test::run_program("unshare", "-n true").exit_code != 0) GTEST_SKIP() << "no private network namespace (root)";
  const std::string json_path = temp_path("lcm_moves.json"), script = temp_path("lcm_moves.sh");
  std::remove(json_path.c_str());
  {
    std::ofstream f(script);
    f << "set -u\n"
         "ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo 2> /dev/null\n"
         "url='udpm://239.255.76.67:7667?ttl=0'\n"
         "send() { what=$1; shift; out=$(" CDPR_COMMAND
         " --lcm-url \"$url\" --wait 4 \"$@\"); "
         "echo \"[$what: exit $?] $out\"; }\n"
      << CDPR_SIM << " " << kRobot << kFrom
      << " --max-cable-speed 2 --realtime --duration 40 --quiet --lcm-url \"$url\" --json " << json_path
      << " > /dev/null 2>&1 &\n"
         "sim=$!\n"
         "for k in 1 2 3 4 5 6 7 8; do sleep 1; out=$("
      << CDPR_COMMAND
      << " --lcm-url \"$url\" --wait 2 move 1.82 0.55 -0.37 0.38 -0.25 0) && break; done\n"
         "echo \"[move: $out]\"\n"
         "sleep 0.5\n"
         "send stop stop\n"
         "sleep 3.5\n"
         "send move2 move 1.82 0.55 -0.37 0.38 -0.25 0\n"
         "sleep 6\n"
         "send shutdown shutdown\n"
         "wait $sim; echo \"[sim: exit $?]\"\n";
  }
  const test::ProgramResult r = test::run_program("unshare", "-n sh " + script);
  const std::string& out = r.out;
  EXPECT_NE(out.find("move started"), std::string::npos) << out;
  EXPECT_NE(out.find("[stop: exit 0] stop requested at"), std::string::npos) << out;
  EXPECT_NE(out.find("[move2: exit 0]"), std::string::npos) << out;
  EXPECT_NE(out.find("[shutdown: exit 0] drives disabled"), std::string::npos) << out;
  EXPECT_NE(out.find("[sim: exit 0]"), std::string::npos) << out;
  std::ifstream f(json_path);
  ASSERT_TRUE(f.good()) << out;
  const json j = json::parse(f, nullptr, false);
  ASSERT_TRUE(j.is_object()) << out;
  ASSERT_EQ(j["moves"].size(), 2u) << j.dump(2);
  const json &stopped = j["moves"][0], &arrived = j["moves"][1];
  for (const json* m : {&stopped, &arrived}) {
    EXPECT_EQ((*m)["source"], "command");
    EXPECT_EQ((*m)["law"], "is");
    EXPECT_EQ((*m)["residual_definition"], "peak |free coordinate - its goal value| after arrival");
  }
  EXPECT_FALSE(stopped["completed"].get<bool>());
  EXPECT_FALSE(stopped["stopped_at"].is_null());
  EXPECT_TRUE(stopped["residual_plant"][0].is_null()) << "a stopped move never arrives";
  EXPECT_TRUE(arrived["completed"].get<bool>()) << arrived.dump(2);
  EXPECT_LT(stopped["started_at"].get<double>(), arrived["started_at"].get<double>());
  for (int k = 0; k < 2; ++k) {
    EXPECT_GT(arrived["residual_plant"][k].get<double>(), 0.0);
    EXPECT_LT(arrived["residual_plant"][k].get<double>(), 0.05) << "rad";
  }
}

// --controlled, declared once for both programs and read by cdpr plan's helper: the coordinates of
// --from and --to that are held (x y z e1 here: e2, e3 free; Section VI's goal with e1 held has a
// slack cable on its straight path, a shorter move has none); a value given for a free coordinate
// is warned about (with the default x y z e3, the goal's e1 0.38 and e2 -0.25 are not held).
const std::string kHeldE1 =
    kRobot + kFrom + " --to 0.8 -0.5 -0.37 -0.2 0 0 --controlled x y z e1 --max-cable-speed 2 --no-lcm --quiet";

TEST(CdprSim, TakesTheControlledCoordinates) {
  const json held = sim_json(kHeldE1);
  ASSERT_TRUE(held.is_object());
  ASSERT_EQ(held["moves"].size(), 1u);
  EXPECT_EQ(held["moves"][0]["free_coordinates"], json::array({"e2", "e3"})) << held.dump(2);
  EXPECT_TRUE(held["moves"][0]["completed"].get<bool>());
  const test::ProgramResult warned = sim(kBase);
  EXPECT_NE(warned.out.find("warning: --to: e1 0.38 is a free coordinate of this robot (x y z e3 are held)"),
            std::string::npos)
      << warned.out;
  const test::ProgramResult e1_held = sim(kHeldE1);
  EXPECT_EQ(e1_held.out.find("warning: --to: e1"), std::string::npos) << e1_held.out;
  EXPECT_NE(e1_held.out.find("warning: --from: e3 0.12 is a free coordinate of this robot (x y z e1 are held)"),
            std::string::npos)
      << e1_held.out;
  const test::ProgramResult bad = sim(kBase + " --controlled x y");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("--controlled needs exactly n = 4 coordinates for this robot, got 2"), std::string::npos)
      << bad.out;
  const test::ProgramResult twice = sim(kBase + " --controlled x y z z");
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.out.find("--controlled names a coordinate twice"), std::string::npos) << twice.out;
}

// Bad input: a clear error, exit 2, nothing simulated.
TEST(CdprSim, RefusesBadInput) {
  struct Case {
    std::string args, message, or_message = "";
  };
  const Case cases[] = {
      {kBase + " --ea -3", "plant: ea: the cables' axial stiffness E*A must be positive"},
      {kBase + " --ea nan", "plant: ea"},
      {kBase + " --cable-damping 1", "cable_damping: a damping ratio in [0, 1)"},
      {kBase + " --cable-damping -0.1", "cable_damping"},
      {kBase + " --platform-damping 0.4 -1", "platform_damping.angular"},
      {kAtRate + " --rate 10", "--rate"},
      {kBase + " --law fast", "--law"},
      {kBase + " --shaper zvx", "--shaper"},
      {kBase + " --to 1 2 3", "--to"},
      {kRobot + " --from 0.36 -0.82 3 -0.35 0.51 0.12 --no-lcm", "--from is not a stable equilibrium"},
      {kRobot + kMove + " --lcm-url bogus://x", "LCM: cannot open bogus://x"},
      {kRobot + kMove + " --no-lcm --can cdpr-no-such-if", "cdpr-no-such-if", "this kernel has no SocketCAN"},
      {"--robot " + test::source_path("tests/data/bad_robots/25-sim-negative-ea.yaml") + kMove + " --no-lcm",
       "sim.ea: the cables' axial stiffness E*A must be positive"},
      {"--robot /nonexistent.yaml" + kMove, "/nonexistent.yaml"},
  };
  for (const Case& c : cases) {
    const std::string json_path = temp_path("refused.json");
    std::remove(json_path.c_str());
    const test::ProgramResult r = sim(c.args + " --json " + json_path);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_NE(r.exit_code, 1) << c.args << " (1 is a fault during motion)";
    EXPECT_TRUE(r.out.find(c.message) != std::string::npos ||
                (!c.or_message.empty() && r.out.find(c.or_message) != std::string::npos))
        << c.args << "\n"
        << r.out;
    EXPECT_EQ(r.out.find("move started"), std::string::npos) << c.args;
    EXPECT_FALSE(std::ifstream(json_path).good()) << c.args << " wrote a summary";
  }
}

}  // namespace
}  // namespace cdpr
