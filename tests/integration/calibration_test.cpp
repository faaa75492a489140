// --calibrate as a user runs it (issue 21): cdpr-sim with the prototype as the model and a "true"
// robot perturbed from it as the plant (CoM ~1 cm, inertia diagonal ±5-8 %, encoder zeros of a few
// mm), measured through its own drives alone (their torque: frequencies and static tensions): the parameters recovered
// within their bounds and their reported 3σ, no cable slack during the excitations, the design's information above
// random poses, the files a user gets, and the next move, shaped with the identified robot in the true plant, swinging
// less than with the nominal one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "program_runner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using nlohmann::json;

const std::string kNominal = test::source_path("targets/robots/unibo-4cable.yaml");
const std::string kFrom = " --from 1.2 -0.2 -0.3 0 0 0";

// An architecture calibrated: its robot file, where it starts, and the calibration's options.
struct Architecture {
  std::string name, file, from, options;
  int poses;
};
const Architecture kFour{"4 cables", kNominal, kFrom, "", 20};
const Architecture kThree{"3 cables", test::source_path("targets/robots/unibo-3cable.yaml"),
                          " --from 1.5 -0.4 -0.5 0 0 0", "", 12};

std::string temp_path(const std::string& name) {
  const std::string path = ::testing::TempDir() + "cdpr_calibration_" + name;
  std::remove(path.c_str());
  return path;
}

struct Truth {
  std::string file;
  Robot robot;
};

// The prototype perturbed: CoM by 1 cm in a random direction, each inertia diagonal entry by 5-8 %
// (random sign), each encoder zero (length_offset) by up to ±4 mm.
Truth make_truth(unsigned seed, const std::string& file = kNominal, const std::string& tag = "") {
  auto nominal = host::load_robot_file(file);
  EXPECT_TRUE(nominal.ok());
  Robot r = nominal->robot;
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vec3<double> d(g(rng), g(rng), g(rng));
  r.com += 0.01 * d.normalized();
  for (int k = 0; k < 3; ++k) r.inertia_com(k, k) *= 1.0 + (u(rng) < 0.5 ? -1.0 : 1.0) * (0.05 + 0.03 * u(rng));
  for (int i = 0; i < r.n; ++i) r.cables[i].winch.length_offset += 0.004 * (2.0 * u(rng) - 1.0);
  std::snprintf(r.name, sizeof r.name, "true-%u", seed);
  Truth t{temp_path("true" + tag + std::to_string(seed) + ".yaml"), r};
  std::ofstream(t.file) << host::robot_to_yaml(r);
  return t;
}

std::string fmt_hz(double f) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", f);
  return b;
}

json read_json(const std::string& path) {
  std::ifstream f(path);
  return f ? json::parse(f, nullptr, false) : json();
}

double sigma_of(const json& report, const std::string& name) {
  for (const json& p : report["parameters"])
    if (p["name"] == name) return p["sigma"].is_number() ? p["sigma"].get<double>() : NAN;
  return NAN;
}

struct Calibrated {
  test::ProgramResult run;
  json summary;
  std::string out;
};

Calibrated calibrate(const Truth& t, unsigned seed, int poses, const Architecture& a = kFour) {
  Calibrated c;
  const std::string tag = a.file == kNominal ? "" : std::to_string(a.poses) + "_" + a.name.substr(0, 1);
  c.out = temp_path("identified" + tag + std::to_string(seed) + ".yaml");
  const std::string json_path = temp_path("summary" + tag + std::to_string(seed) + ".json");
  c.run = test::run_program(CDPR_SIM, "--robot " + a.file + " --plant-robot " + t.file + a.from +
                                          " --calibrate --poses " + std::to_string(poses) + " --out " + c.out +
                                          " --json " + json_path + " --no-lcm --quiet" + a.options);
  c.summary = read_json(json_path);
  return c;
}

class Calibration : public ::testing::TestWithParam<unsigned> {};

TEST_P(Calibration, RecoversThePlantRobotThroughItsDrivesAlone) {
  const unsigned seed = GetParam();
  const Truth truth = make_truth(seed);
  const Calibrated c = calibrate(truth, seed, 20);
  ASSERT_EQ(c.run.exit_code, 0) << c.run.out;
  ASSERT_TRUE(c.summary.is_object()) << c.run.out;
  const json& report = c.summary["calibration"];
  ASSERT_TRUE(report.is_object()) << c.run.out;
  // Every pose asked for is visited: one the visiting chain refuses is replaced by the next spare.
  EXPECT_EQ(report["poses_recorded"].get<int>(), 20) << c.run.out;
  EXPECT_GE(report["rows"].get<int>(), 18) << "poses without a frequency\n" << c.run.out;
  // The design: more information than random sets of as many poses.
  EXPECT_GT(report["design"]["log_det"].get<double>(), report["design"]["log_det_random_max"].get<double>());
  // The excitations never slackened a cable, and every move was accepted (winch limits, tensions).
  EXPECT_EQ(c.summary["slack_events"].get<int>(), 0);
  for (const json& m : c.summary["moves"]) {
    EXPECT_FALSE(m["forced"].get<bool>());
    for (const json& tmin : m["min_tension_plant"]) EXPECT_GT(tmin.get<double>(), 1.0);
  }
  // The identified robot file, read as any robot file.
  auto id = host::load_robot_file(c.out);
  ASSERT_TRUE(id.ok()) << id.error().message;
  const Robot& r = id->robot;
  const char* axes[] = {"com.x", "com.y", "com.z"};
  for (int k = 0; k < 3; ++k) {
    const double err = r.com[k] - truth.robot.com[k];
    EXPECT_LT(std::fabs(err), 1.5e-3) << axes[k] << " seed " << seed;
    EXPECT_LT(std::fabs(err), 3.0 * sigma_of(report, axes[k])) << axes[k] << " seed " << seed;
  }
  std::printf(
      "seed %u: CoM error %+.2f %+.2f %+.2f mm (sigma %.2f %.2f %.2f); inertia diagonal %+.2f %+.2f %+.2f %%; zeros",
      seed, 1e3 * (r.com[0] - truth.robot.com[0]), 1e3 * (r.com[1] - truth.robot.com[1]),
      1e3 * (r.com[2] - truth.robot.com[2]), 1e3 * sigma_of(report, "com.x"), 1e3 * sigma_of(report, "com.y"),
      1e3 * sigma_of(report, "com.z"), 100 * (r.inertia_com(0, 0) / truth.robot.inertia_com(0, 0) - 1),
      100 * (r.inertia_com(1, 1) / truth.robot.inertia_com(1, 1) - 1),
      100 * (r.inertia_com(2, 2) / truth.robot.inertia_com(2, 2) - 1));
  for (int i = 0; i < r.n; ++i)
    std::printf(" %+.2f (%.2f)", 1e3 * (r.cables[i].winch.length_offset - truth.robot.cables[i].winch.length_offset),
                1e3 * sigma_of(report, "offset." + std::to_string(i + 1)));
  std::printf(" mm\n");
  // Within 3 % (found within 1 %; I_zz was 2.5-3.3 % high before the measured frequencies were
  // re-expressed for the rigid model: elastic cables lower every frequency a little).
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(std::fabs(r.inertia_com(k, k) / truth.robot.inertia_com(k, k) - 1.0), 0.03)
        << "inertia " << k << k << " seed " << seed;
  // The encoder zeros: in the identified file's length_offset (the model's were 0).
  for (int i = 0; i < r.n; ++i) {
    const double err = r.cables[i].winch.length_offset - truth.robot.cables[i].winch.length_offset;
    const double sigma = sigma_of(report, "offset." + std::to_string(i + 1));
    EXPECT_LT(std::fabs(err), 3.0 * sigma) << "cable " << i + 1 << " seed " << seed;
    // Within 1 mm: the frequencies alone left 1.45 mm (σ 0.3-0.6 mm); the drives' static torque as a
    // measured tension (through the rated torque 0x6076 the master reads) brings it to 0.5 mm.
    EXPECT_LT(std::fabs(err), 1.0e-3) << "cable " << i + 1 << " seed " << seed;
  }
  // The companions: the rows cdpr ident reads, the records cdpr estimate reads.
  const std::string stem = c.out.substr(0, c.out.size() - 5);
  EXPECT_TRUE(read_json(stem + ".rows.json")["rows"].is_array());
  EXPECT_TRUE(read_json(stem + ".experiments.json")["rows"].is_array());
  std::ifstream csv(stem + ".pose01.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,torque_1,torque_2,torque_3,torque_4");
  // The PNG where gnuplot is installed (tools/scripts/setup.sh installs it), named in the report.
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    ASSERT_TRUE(report["png"].is_string());
    EXPECT_GT(std::ifstream(report["png"].get<std::string>(), std::ios::binary | std::ios::ate).tellg(), 10000);
  }

  // What it buys: the same move, shaped for each model (the non-robust multi-mode ZV shaper, which
  // nulls exactly the frequencies its model gives), in the true plant. T = 3 s: at 1.5 s the
  // generator's own residual (0.012 rad, its prediction with the exact model) is as large as what
  // a model error adds, at 3 s it is 0.002 rad.
  auto residual = [&](const std::string& model) {
    const std::string path = temp_path("move" + std::to_string(seed) + ".json");
    const test::ProgramResult m = test::run_program(
        CDPR_SIM, "--robot " + model + " --plant-robot " + truth.file +
                      " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --max-cable-speed 2"
                      " --shaper multi --T 3 --no-lcm --quiet --json " +
                      path);
    EXPECT_EQ(m.exit_code, 0) << m.out;
    const json j = read_json(path);
    double worst = 0.0;
    for (const json& v : j["moves"][0]["residual_plant"]) worst = std::fmax(worst, v.get<double>());
    return worst;
  };
  // The floor: the same move shaped with the true robot itself (what no calibration can beat).
  const double nominal = residual(kNominal), identified = residual(c.out), floor = residual(truth.file);
  std::printf(
      "seed %u: residual in the true plant, nominal %.4f rad, identified %.4f rad (ratio %.2f), the true "
      "robot's own %.4f rad; above it %.4f -> %.4f (ratio %.2f)\n",
      seed, nominal, identified, identified / nominal, floor, nominal - floor, identified - floor,
      (identified - floor) / (nominal - floor));
  // Where the nominal robot's error shows in this move (its residual over twice the floor), the
  // identified one leaves at most 0.6x of it; always, at most 0.6x of what the nominal adds above the floor.
  if (nominal > 2.0 * floor) EXPECT_LE(identified, 0.6 * nominal);
  EXPECT_LE(identified - floor, 0.6 * (nominal - floor));
}

INSTANTIATE_TEST_SUITE_P(Seeds, Calibration, ::testing::Values(1u, 2u, 3u));

// The other architectures (issue 44): the paper's 3-cable prototype, seeded true robots as above.
// Recovered within the same bounds; the fit explains its records (reduced chi2 under --max-chi2);
// pose by pose, every mode the estimator reports is the true robot's mode of that rank (its
// frequency at the same lengths, through the true encoder zeros, within 1 %: a pairing crossed
// between two modes would be 7 % or more off), and at most one mode per pose is not found.
// More seeds: CDPR_CALIBRATION_SEEDS=N (each calibration is ~7 s of wall time on this machine).
struct ArchitectureCase {
  const Architecture* arch;
  unsigned seed;
};

class CalibrationArchitectures : public ::testing::TestWithParam<ArchitectureCase> {};

TEST_P(CalibrationArchitectures, RecoversTheTrueRobotAndPairsEveryModeFound) {
  const Architecture& a = *GetParam().arch;
  const unsigned seed = GetParam().seed;
  const Truth truth = make_truth(seed, a.file, std::to_string(a.poses) + a.name.substr(0, 1));
  const Calibrated c = calibrate(truth, seed, a.poses, a);
  ASSERT_EQ(c.run.exit_code, 0) << a.name << " seed " << seed << "\n" << c.run.out;
  const json& report = c.summary["calibration"];
  ASSERT_TRUE(report.is_object()) << c.run.out;
  EXPECT_EQ(report["poses_recorded"].get<int>(), a.poses) << c.run.out;
  const double chi2 = report["chi2_reduced"].get<double>();
  EXPECT_LT(chi2, 3.0) << c.run.out;
  auto id = host::load_robot_file(c.out);
  ASSERT_TRUE(id.ok()) << id.error().message;
  const Robot& r = id->robot;
  std::printf("%s seed %u: CoM error %+.2f %+.2f %+.2f mm; inertia diagonal %+.2f %+.2f %+.2f %%; zeros",
              a.name.c_str(), seed, 1e3 * (r.com[0] - truth.robot.com[0]), 1e3 * (r.com[1] - truth.robot.com[1]),
              1e3 * (r.com[2] - truth.robot.com[2]), 100 * (r.inertia_com(0, 0) / truth.robot.inertia_com(0, 0) - 1),
              100 * (r.inertia_com(1, 1) / truth.robot.inertia_com(1, 1) - 1),
              100 * (r.inertia_com(2, 2) / truth.robot.inertia_com(2, 2) - 1));
  for (int i = 0; i < r.n; ++i)
    std::printf(" %+.2f", 1e3 * (r.cables[i].winch.length_offset - truth.robot.cables[i].winch.length_offset));
  std::printf(" mm; reduced chi2 %.3g\n", chi2);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::fabs(r.com[k] - truth.robot.com[k]), 1.5e-3) << "com " << k << " seed " << seed;
    EXPECT_LT(std::fabs(r.inertia_com(k, k) / truth.robot.inertia_com(k, k) - 1.0), 0.03) << "inertia " << k;
  }
  for (int i = 0; i < r.n; ++i)
    EXPECT_LT(std::fabs(r.cables[i].winch.length_offset - truth.robot.cables[i].winch.length_offset), 1.0e-3)
        << "cable " << i + 1 << " seed " << seed;
  // Pose by pose: the modes found against the true robot's at the same lengths.
  const std::string stem = c.out.substr(0, c.out.size() - 5);
  const json rows = read_json(stem + ".rows.json")["rows"];
  ASSERT_TRUE(rows.is_array());
  int found = 0, modes = 0;
  for (const json& row : rows) {
    VecN<double> l(r.n);
    Vec6<double> guess;
    for (int i = 0; i < r.n; ++i) l[i] = row["l"][i].get<double>() + truth.robot.cables[i].winch.length_offset;
    for (int k = 0; k < 6; ++k) guess[k] = row["pose"][k].get<double>();
    EquilibriumAnalysis eq;
    ASSERT_EQ(analyse_at_lengths(truth.robot, l, guess, AnalysisOptions{}, eq), Status::kOk);
    const json& f = row["f_exp"];
    ASSERT_EQ(static_cast<int>(f.size()), eq.modal.lambda);
    int here = 0;
    std::printf("  pose %d:", row["exp"].get<int>());
    for (int j = 0; j < eq.modal.lambda; ++j) {
      const double fe = f[j].get<double>(), ft = eq.modal.frequencies_hz[j];
      std::printf(" %s/%.4f", fe > 0.0 ? fmt_hz(fe).c_str() : "not found", ft);
      if (!(fe > 0.0)) continue;  // the rows' format: 0 = not found
      ++here;
      EXPECT_LT(std::fabs(fe / ft - 1.0), 0.01) << "pose " << row["exp"] << " mode " << j + 1 << ": measured " << fe
                                                << " Hz, the true robot's " << ft << " Hz";
    }
    std::printf(" Hz (measured/true)\n");
    EXPECT_GE(here, eq.modal.lambda - 1) << "pose " << row["exp"];
    found += here;
    modes += eq.modal.lambda;
  }
  std::printf("%s seed %u: %d of %d modes found over %zu poses\n", a.name.c_str(), seed, found, modes, rows.size());
}

std::vector<ArchitectureCase> architecture_cases() {
  const char* more = std::getenv("CDPR_CALIBRATION_SEEDS");
  const unsigned seeds = more ? static_cast<unsigned>(std::max(1, std::atoi(more))) : 2u;
  std::vector<ArchitectureCase> cases;
  // From 3: seed 2's true robot swings 0.5 rad and slackens every cable on the first approach from
  // --from (the plant, not the calibration; seeds 3-7 are measured in docs/calibration.md).
  for (unsigned s = 0; s < seeds; ++s) cases.push_back({&kThree, 3u + s});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Seeds, CalibrationArchitectures, ::testing::ValuesIn(architecture_cases()),
                         [](const ::testing::TestParamInfo<ArchitectureCase>& info) {
                           return std::to_string(info.param.arch->poses) + "poses_" +
                                  info.param.arch->name.substr(0, 1) + "cables_seed" + std::to_string(info.param.seed);
                         });

TEST(CalibrationOptions, BadOnesAreRefusedBeforeAnythingMoves) {
  const std::string base = "--robot " + kNominal + kFrom + " --no-lcm --quiet --calibrate";
  test::ProgramResult r = test::run_program(CDPR_SIM, base);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--calibrate needs --out"), std::string::npos) << r.out;
  r = test::run_program(CDPR_SIM, base + " --out " + kNominal);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = test::run_program(CDPR_SIM, base + " --out " + temp_path("x.yaml") + " --calibration-params com,nonsense");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("nonsense"), std::string::npos) << r.out;
  // Without --from there is no pose to start from.
  r = test::run_program(CDPR_SIM, "--robot " + kNominal + " --no-lcm --quiet --calibrate --out " + temp_path("y.yaml"));
  EXPECT_NE(r.exit_code, 0) << r.out;
}

// A fit that does not explain its records (a reduced chi2 above --max-chi2, here set below any fit's)
// writes no robot file and fails; the rows and the report are written (a user's 3-cable robot, 8 poses).
TEST(CalibrationOptions, AFitThatDoesNotExplainItsRecordsWritesNoRobot) {
  const std::string out = temp_path("u3.yaml");
  const test::ProgramResult r =
      test::run_program(CDPR_SIM, "--robot " + test::source_path("tests/data/user_robots/user-3cable-b.yaml") +
                                      " --from 0.2 -0.5 0.8 0 0 0 --calibrate --poses 8 --max-chi2 1e-6 --out " + out +
                                      " --no-lcm --quiet --rate 1000");  // at 500 Hz no mode clears the noise
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("the fit does not explain the records"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no robot file written"), std::string::npos) << r.out;
  EXPECT_TRUE(read_json(out.substr(0, out.size() - 5) + ".report.json")["poses"].is_array());
  EXPECT_FALSE(std::ifstream(out).good());
  EXPECT_TRUE(read_json(out.substr(0, out.size() - 5) + ".rows.json")["rows"].is_array());
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {

// The same code path on the robot: winch-controller --calibrate (here on its in-process loopback drives,
// which carry no platform: their torque is friction and noise, so there is nothing to identify) visits
// the pose in real time, records every drive at the cycle rate, writes the record, and says why no
// frequency came out instead of writing a robot.
TEST(CalibrationOnTheController, RecordsThroughTheSameRunner) {
  const std::string out = temp_path("controller.yaml");
  const test::ProgramResult r =
      test::run_program(CDPR_WINCH_CONTROLLER, "--robot " + kNominal + kFrom +
                                                   " --calibrate --poses 1 --settle 0 --record 2 --rate 250 --out " +
                                                   out + " --no-realtime --enable-on-start --no-lcm --quiet");
  EXPECT_NE(r.out.find("calibration: 1 of the 1 poses asked for recorded"), std::string::npos) << r.out;
  std::ifstream csv(out.substr(0, out.size() - 5) + ".pose01.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t,torque_1,torque_2,torque_3,torque_4");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  // Every cycle of the 2 s at 250 Hz is a row (500); a loaded host's stalls drop periods (the
  // real-time clock skips them), so half of them is the bound.
  EXPECT_GE(rows, 250) << "2 s at 250 Hz";
  if (r.exit_code == 0)  // a robot file only when something was identified
    EXPECT_TRUE(host::load_robot_file(out).ok());
  else
    EXPECT_NE(r.out.find("no pose gave a frequency"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace cdpr
