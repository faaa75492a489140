// The cdpr CLI as a script would use it: JSON keys of design.md §4, text output, the PNG plot,
// and failures that exit non-zero with "status" and "error".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <iterator>

#include <fstream>
#include <sstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "program_runner.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

using CliRun = test::ProgramResult;

CliRun cdpr(const std::string& args) {
  return test::run_program(CDPR_CLI, args, 0.0, test::Output::kStdout);
}

std::string robot(const char* name) {
  return test::source_path(std::string("targets/robots/") + name + ".yaml");
}

TEST(Cli, FreqFromPoseGivesTheContractKeys) {
  const CliRun r = cdpr("freq --robot " + robot("unibo-4cable") + " --pose 0.36 -0.82 -0.37 0 0 0.12 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["pose"].size(), 6u);
  EXPECT_EQ(j["tensions"].size(), 4u);
  EXPECT_EQ(j["stable"], true);
  ASSERT_EQ(j["frequencies_hz"].size(), 2u);
  EXPECT_LE(j["frequencies_hz"][0].get<double>(), j["frequencies_hz"][1].get<double>());
  EXPECT_NEAR(j["pose"][3].get<double>(), -0.35, 0.02);  // the paper's ζs
  EXPECT_NEAR(j["pose"][4].get<double>(), 0.51, 0.02);
}

TEST(Cli, FreqFromLengthsFindsTheSamePose) {
  const CliRun a = cdpr("freq --robot " + robot("unibo-4cable") + " --pose 1.0 -0.2 -0.3 0 0 0.05 --json");
  ASSERT_EQ(a.exit_code, 0);
  const auto ja = nlohmann::json::parse(a.out);
  std::string lengths;
  for (const auto& l : ja["lengths"]) lengths += " " + std::to_string(l.get<double>());
  const CliRun b = cdpr("freq --robot " + robot("unibo-4cable") + " --lengths" + lengths + " --json");
  ASSERT_EQ(b.exit_code, 0) << b.out;
  const auto jb = nlohmann::json::parse(b.out);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(jb["pose"][k].get<double>(), ja["pose"][k].get<double>(), 1e-5);
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(jb["frequencies_hz"][k].get<double>(), ja["frequencies_hz"][k].get<double>(), 1e-5);
}

// Issue 37: heavy cables. The massless model at the top level (as before, `tensions_pulley` beside
// `tensions`), the elastic catenary at the same lengths under `catenary`, a warning past 1 %.
TEST(Cli, FreqGivesTheCatenaryOfHeavyCables) {
  const std::string stadium = test::source_path("tests/data/heavy_cables/stadium-4cable.yaml");
  const CliRun r = cdpr("freq --robot " + stadium + " --lengths 60.5 60.5 60.5 60.5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  // The file's 0.2 m pulleys take 0.4 m of each cable round their arcs (issue 37's 12.448 m and
  // 12.594 m are for point pulleys: tests/unit/catenary_equilibrium_test.cpp).
  EXPECT_NEAR(j["pose"][2].get<double>(), 13.0775, 5e-4);  // the massless model's
  EXPECT_EQ(j["tensions_pulley"], j["tensions"]);
  const auto& c = j["catenary"];
  EXPECT_NEAR(c["pose"][2].get<double>(), 13.2182, 5e-4);
  EXPECT_NEAR(c["tensions"][0].get<double>(), 204.48, 0.01);
  EXPECT_NEAR(c["tensions_pulley"][0].get<double>(), 212.80, 0.01);
  EXPECT_NEAR(c["string_modes_hz"][0][0].get<double>(),
              0.5 / c["free_lengths"][0].get<double>() * std::sqrt(0.5 * (204.48 + 212.80) / 0.05), 1e-3);
  EXPECT_GT(c["validity"]["tension_error"].get<double>(), 0.2);
  ASSERT_EQ(c["frequencies_hz"].size(), 6u);  // the platform's six on catenaries (catenary_modes_test)
  EXPECT_NEAR(c["frequencies_hz"][0].get<double>(), 0.982, 1e-3);
  EXPECT_TRUE(c["stable"].get<bool>());
  ASSERT_GE(j["warnings"].size(), 1u);
  bool off = false, couple = false;
  for (const auto& w : j["warnings"]) {
    off = off || w.get<std::string>().find("the massless model is off by") != std::string::npos;
    couple = couple || w.get<std::string>().find("transverse mode") != std::string::npos;
  }
  EXPECT_TRUE(off) << j["warnings"];
  EXPECT_TRUE(couple) << j["warnings"];  // 0.52 / 1.04 Hz among 0.98-3.6 Hz
  // Massless cables: both ends pull the same, and no catenary.
  const CliRun m = cdpr("freq --robot " + robot("unibo-4cable") + " --pose 1.0 -0.2 -0.3 0 0 0.05 --json");
  ASSERT_EQ(m.exit_code, 0);
  const auto jm = nlohmann::json::parse(m.out);
  EXPECT_EQ(jm["tensions_pulley"], jm["tensions"]);
  EXPECT_FALSE(jm.contains("catenary"));
  const CliRun text = cdpr("freq --robot " + stadium + " --pose 0 0 12 0 0 0");
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("at the pulley"), std::string::npos) << text.out;
}

TEST(Cli, FreqTextIsReadable) {
  const CliRun r = cdpr("freq --robot " + robot("unibo-2cable") + " --pose 0.83 -0.54 -0.67 0 0 0");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("natural frequencies"), std::string::npos);
  EXPECT_NE(r.out.find("stable"), std::string::npos);
  EXPECT_EQ(r.out.find('{'), std::string::npos);
}

TEST(Cli, PathWritesSamplesRangeAndPlot) {
  const std::string png = testing::TempDir() + "cdpr_path_test.png";
  std::remove(png.c_str());
  const CliRun r = cdpr("path --robot " + robot("unibo-4cable") +
                        " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --samples 41 --json"
                        " --plot " +
                        png);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["samples"].size(), 41u);
  EXPECT_EQ(j["samples"][0]["s"], 0.0);
  EXPECT_EQ(j["samples"][40]["s"], 1.0);
  EXPECT_EQ(j["samples"][7]["pose"].size(), 6u);
  EXPECT_EQ(j["samples"][7]["frequencies_hz"].size(), 2u);
  EXPECT_NEAR(j["f_min"].get<double>(), 1.19, 0.03);
  EXPECT_NEAR(j["f_max"].get<double>(), 2.21, 0.03);
  std::ifstream f(png, std::ios::binary);
  ASSERT_TRUE(f) << "no plot at " << png;
  char magic[8] = {};
  f.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

TEST(Cli, ShaperGivesThePaperImpulses) {
  const CliRun r = cdpr("shaper --freqs 1.19 1.7 2.21 --type multi --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["impulses"].size(), 4u);
  EXPECT_NEAR(j["impulses"][0]["a"].get<double>(), 0.1575, 5e-5);
  EXPECT_NEAR(j["impulses"][3]["t"].get<double>(), 0.882, 5e-4);
  EXPECT_NEAR(j["duration"].get<double>(), 0.882, 5e-4);
  const CliRun band = cdpr("shaper --band 1.19 2.21 --tolerance 0.05 --json");
  ASSERT_EQ(band.exit_code, 0);
  const auto b = nlohmann::json::parse(band.out);
  EXPECT_LT(b["duration"].get<double>(), 0.882);
  EXPECT_LE(b["max_residual"].get<double>(), 0.05);
  const CliRun zv = cdpr("shaper --freqs 1.7 --type zv");
  EXPECT_EQ(zv.exit_code, 0);
  EXPECT_NE(zv.out.find("0.29412"), std::string::npos) << zv.out;
}

TEST(Cli, PlanReportsTheThreeLaws) {
  const std::string png = testing::TempDir() + "cdpr_plan_test.png";
  std::remove(png.c_str());
  const CliRun r = cdpr("plan --robot " + robot("unibo-4cable") +
                        " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --hold 1 --json"
                        " --plot " +
                        png);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["laws"].size(), 3u);
  for (const auto& law : j["laws"]) {
    EXPECT_EQ(law["residual_amplitude"].size(), 2u);
    EXPECT_EQ(law["min_tension"].size(), 4u);
    EXPECT_GT(law["duration"].get<double>(), 1.4);
  }
  EXPECT_EQ(j["laws"][0]["law"], "std");
  EXPECT_EQ(j["laws"][0]["status"], "kSlackCable");  // refused: a cable would go slack
  EXPECT_EQ(j["laws"][1]["status"], "ok");
  EXPECT_LT(j["laws"][1]["residual_amplitude"][0].get<double>(), j["laws"][2]["residual_amplitude"][0].get<double>());
  std::ifstream f(png, std::ios::binary);
  EXPECT_TRUE(f) << "no plot at " << png;
  // Only STD_T: everything refused, so the command fails with the status.
  const CliRun only =
      cdpr("plan --robot " + robot("unibo-4cable") +
           " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --law std --json");
  EXPECT_NE(only.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(only.out)["status"], "kSlackCable");
}

// The plan compares the laws by the simulated internal dynamics, not by the linear bound alone. On a
// user's robot (tests/data/user_robots/user-3cable-b, from ../shared/data/user-robots: centre of mass
// 1 cm below the attachments) the shaped law is worse than the unshaped one of the same duration while the bound says
// the opposite: the plan recommends STD_{T+dT} and warns that bound and simulation disagree; on Section VI it
// recommends STD_T-IS. --disagreement sets the factor of the warning.
TEST(Cli, PlanRecommendsTheLawTheSimulationFavours) {
  const std::string user = test::source_path("tests/data/user_robots/user-3cable-b.yaml");
  const std::string move = " --from 0.2 -0.5 0.8 0 0 0 --to 0.5 -0.2 1.2 0 0 0 --T 1.5 --json";
  const CliRun r = cdpr("plan --robot " + user + move);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["recommended"], "std-long");
  ASSERT_FALSE(j["warnings"].empty());
  bool names_the_pair = false;
  for (const auto& w : j["warnings"])
    names_the_pair = names_the_pair || (w.get<std::string>().find("STD_T-IS leaves 0.19x the residual of STD_{T+dT}") !=
                                        std::string::npos);
  EXPECT_TRUE(names_the_pair) << j["warnings"].dump();
  const auto& is = j["laws"][1];
  EXPECT_LT(is["linear_bound"].get<double>(), j["laws"][2]["linear_bound"].get<double>());  // the bound: IS better
  EXPECT_GT(is["residual_amplitude"][0].get<double>(), j["laws"][2]["residual_amplitude"][0].get<double>());  // not so
  EXPECT_EQ(is["residual_units"][0], "rad");
  EXPECT_EQ(is["impulses"].size(), 4u);
  EXPECT_NEAR(is["design_hz"][0].get<double>(), 0.693, 1e-3);
  const auto quiet = nlohmann::json::parse(cdpr("plan --robot " + user + move + " --disagreement 100").out);
  EXPECT_TRUE(quiet["warnings"].empty());
  EXPECT_EQ(quiet["recommended"], "std-long");
  const CliRun text = cdpr("plan --robot " + user + " --from 0.2 -0.5 0.8 0 0 0 --to 0.5 -0.2 1.2 0 0 0 --T 1.5");
  EXPECT_NE(text.out.find("recommended: STD_{T+dT}"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("e1 0.0997 rad"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("impulses (t s, A): (0.0000, 0.2309)"), std::string::npos) << text.out;

  const auto section6 = nlohmann::json::parse(
      cdpr("plan --robot " + robot("unibo-4cable") +
           " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --rigid-cables --json")
          .out);
  EXPECT_EQ(section6["recommended"], "is");
}

// What a new user met (issue 12): a pose whose tension is 2e-11 N is reported with a warning (and
// --tension-margin sets it); a move to where one is gives nothing to do; --T with --vmax is refused;
// --help shows the defaults and the real count of values; a file without winch entries works.
TEST(Cli, ClearInputsDefaultsAndOutputs) {
  const std::string user_a = test::source_path("tests/data/user_robots/user-3cable-a.yaml");
  const auto edge = nlohmann::json::parse(cdpr("freq --robot " + user_a + " --pose 0 0 1 0 0 0 --json").out);
  ASSERT_EQ(edge["warnings"].size(), 1u) << edge.dump();
  EXPECT_NE(edge["warnings"][0].get<std::string>().find("cable 2's tension is 1.96e-11 N"), std::string::npos);
  const auto no_margin =
      nlohmann::json::parse(cdpr("freq --robot " + user_a + " --pose 0 0 1 0 0 0 --tension-margin 0 --json").out);
  EXPECT_TRUE(no_margin["warnings"].empty());
  const auto safe = nlohmann::json::parse(
      cdpr("freq --robot " + robot("unibo-4cable") + " --pose 0.36 -0.82 -0.37 0 0 0.12 --json").out);
  EXPECT_TRUE(safe["warnings"].empty());

  const std::string here = " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 0.36 -0.82 -0.37 -0.35 0.51 0.12";
  const CliRun same = cdpr("plan --robot " + robot("unibo-4cable") + here);
  EXPECT_EQ(same.exit_code, 0);
  EXPECT_NE(same.out.find("nothing to do"), std::string::npos) << same.out;
  EXPECT_TRUE(
      nlohmann::json::parse(cdpr("plan --robot " + robot("unibo-4cable") + here + " --json").out)["laws"].empty());

  const CliRun both =
      test::run_program(CDPR_CLI,
                        "plan --robot " + robot("unibo-4cable") +
                            " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 "
                            "--T 3 --vmax 1 1 1 1 --amax 2 2 2 2",
                        0.0, test::Output::kBoth);
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.out.find("--T excludes --vmax"), std::string::npos) << both.out;

  const CliRun help = cdpr("plan --help");
  for (const char* shown : {"--T FLOAT=1.5", "--alpha FLOAT=0.2", "=500", "--min-tension FLOAT=1", "=multi"})
    EXPECT_NE(help.out.find(shown), std::string::npos) << shown;
  const CliRun freq_help = cdpr("freq --help");
  EXPECT_NE(freq_help.out.find("--lengths L1 .. Ln"), std::string::npos) << freq_help.out;
  EXPECT_EQ(freq_help.out.find("L1 .. Ln x 2"), std::string::npos) << freq_help.out;

  // The plan CSV at a slow rate: one row per control period, no duplicates.
  const std::string csv = testing::TempDir() + "cdpr_plan_50hz.csv";
  ASSERT_EQ(
      cdpr("plan --robot " + robot("unibo-4cable") +
           " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --law is --rate 50 --csv " + csv)
          .exit_code,
      0);
  {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);  // header
    double previous = -1.0;
    int rows = 0;
    while (std::getline(in, line)) {
      const double t = std::stod(line.substr(line.find(',') + 1));
      if (rows > 0) EXPECT_NEAR(t - previous, 0.02, 1e-6) << line;
      previous = t;
      ++rows;
    }
    EXPECT_GT(rows, 100);
  }

  // A unit slip (the user's attachments in millimetres): the loader warns on the scale, freq on the
  // tensions (about 1000 N on a 2 kg plate).
  {
    std::ifstream in(test::source_path("tests/data/user_robots/user-3cable-b.yaml"));
    std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"attachment: [-0.1449, -0.0388, 0]", "attachment: [-144.9, -38.8, 0]"},
          {"attachment: [0.1061, -0.1061, 0]", "attachment: [106.1, -106.1, 0]"},
          {"attachment: [0.0388, 0.1449, 0]", "attachment: [38.8, 144.9, 0]"}})
      yaml.replace(yaml.find(from), from.size(), to);
    const std::string mm = testing::TempDir() + "cdpr_user_robot_mm.yaml";
    std::ofstream(mm) << yaml;
    const CliRun slip =
        test::run_program(CDPR_CLI, "freq --robot " + mm + " --pose 0 0 1 0 0 0", 0.0, test::Output::kBoth);
    EXPECT_NE(slip.out.find("cables[0].attachment: 150 m from P: is the file in millimetres?"), std::string::npos)
        << slip.out;
    EXPECT_NE(slip.out.find("holds a platform of 19.62 N weight"), std::string::npos) << slip.out;
  }

  // Errors that say what to change.
  auto error_of = [&](const std::string& args) {
    return nlohmann::json::parse(cdpr(args + " --json").out)["error"].get<std::string>();
  };
  const std::string r4 = robot("unibo-4cable");
  EXPECT_NE(error_of("freq --robot " + r4 + " --lengths 0.1 0.1 0.1 0.1")
                .find("cables 1 and 2 cannot both reach the platform"),
            std::string::npos);
  EXPECT_NE(error_of("freq --robot " + r4 + " --pose 4 3 -0.5 0 0 0").find("the nearest pose with every cable taut"),
            std::string::npos);
  EXPECT_NE(error_of("freq --robot " + r4 + " --pose 1 -0.2 0.6 0 0 0").find("not below the lowest pulley (0.521 m)"),
            std::string::npos);
  EXPECT_NE(error_of("plan --robot " + r4 +
                     " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --alpha 0.9")
                .find("--alpha 0.9 is outside (0, 0.5]"),
            std::string::npos);

  const CliRun no_winch = cdpr("freq --robot " + test::source_path("tests/data/robot_without_winch_entry.yaml") +
                               " --pose 0.36 -0.82 -0.37 0 0 0.12");
  EXPECT_EQ(no_winch.exit_code, 0) << no_winch.out;
}

// The workspace map contains Section VI's start and goal (grid points placed on them) and agrees with
// `freq` at its points: where the map says slack, freq says slack; where it says feasible, freq finds
// a stable equilibrium with every cable above the margin. A higher margin leaves fewer points.
TEST(Cli, WorkspaceMapContainsSectionSixAndAgreesWithFreq) {
  const std::string r4 = robot("unibo-4cable");
  const std::string corners = " --x 0.36 1.82 --y -0.82 0.55 --z -0.37 --grid 2 --json";
  const auto start = nlohmann::json::parse(cdpr("workspace --robot " + r4 + corners + " --angles 0.12").out);
  ASSERT_EQ(start["status"], "ok") << start.dump();
  EXPECT_TRUE(start["slices"][0]["points"][0]["feasible"].get<bool>());  // ζs = (0.36, -0.82, -0.37, e3 0.12)
  EXPECT_NEAR(start["slices"][0]["points"][0]["pose"][3].get<double>(), -0.3469, 1e-4);  // its e1, as freq gives
  const auto goal = nlohmann::json::parse(cdpr("workspace --robot " + r4 + corners + " --angles 0").out);
  EXPECT_TRUE(goal["slices"][0]["points"][3]["feasible"].get<bool>());  // ζe = (1.82, 0.55, -0.37, e3 0)

  const CliRun map = cdpr("workspace --robot " + r4 + " --grid 9 --json");
  ASSERT_EQ(map.exit_code, 0) << map.out;
  const auto j = nlohmann::json::parse(map.out);
  int slack_checked = 0, feasible_checked = 0;
  for (const auto& slice : j["slices"])
    for (const auto& p : slice["points"]) {
      const bool slack = p["status"] == "kSlackCable", feasible = p["feasible"].get<bool>();
      if (!(slack && slack_checked < 4) && !(feasible && feasible_checked < 4)) continue;
      std::string pose;
      for (int k = 0; k < 6; ++k) {
        char b[32];
        std::snprintf(b, sizeof b, " %.12g", p["pose"][k].get<double>());
        pose += b;
      }
      const auto f = nlohmann::json::parse(cdpr("freq --robot " + r4 + " --pose" + pose + " --json").out);
      if (slack) {
        EXPECT_EQ(f["status"], "kSlackCable") << pose;
        ++slack_checked;
      } else {
        EXPECT_EQ(f["status"], "ok") << pose;
        EXPECT_TRUE(f["stable"].get<bool>()) << pose;
        double lowest = 1e300;
        for (const auto& t : f["tensions"]) lowest = std::min(lowest, t.get<double>());
        EXPECT_GE(lowest, 1.0) << pose;
        ++feasible_checked;
      }
    }
  EXPECT_EQ(slack_checked, 4);
  EXPECT_EQ(feasible_checked, 4);
  const auto strict =
      nlohmann::json::parse(cdpr("workspace --robot " + r4 + " --grid 9 --tension-margin 10 --json").out);
  EXPECT_LT(strict["feasible"].get<int>(), j["feasible"].get<int>());
  EXPECT_GT(strict["feasible"].get<int>(), 0);
  // Text and PNG.
  const std::string png = testing::TempDir() + "cdpr_workspace_test.png";
  std::remove(png.c_str());
  const CliRun text = cdpr("workspace --robot " + robot("unibo-3cable") + " --grid 7 --plot " + png);
  EXPECT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("points feasible"), std::string::npos) << text.out;
  EXPECT_TRUE(std::ifstream(png, std::ios::binary).good());
  EXPECT_NE(cdpr("workspace --robot " + r4 + " --angles 0 0 --json").exit_code, 0);  // 4 cables hold one angle
}

// The plan search on the user's robot: its best plan meets both bounds when planned again by
// `cdpr plan` (the same dry run), and it is not longer than the best of the coarse grid over the same
// laws, each grid point planned independently; the Pareto front is ordered and non-dominated.
TEST(Cli, TuneFindsAPlanWithinItsBoundsNoLongerThanTheGrid) {
  const std::string user = test::source_path("tests/data/user_robots/user-3cable-b.yaml");
  const std::string move = " --from 0.2 -0.5 0.8 0 0 0 --to 0.5 -0.2 1.2 0 0 0 --hold 1";
  const std::string png = testing::TempDir() + "cdpr_tune_test.png";
  std::remove(png.c_str());
  const CliRun r =
      cdpr("tune --robot " + user + move +
           " --max-residual 0.03 --alpha 0.5 --shapers ei --tolerances 0.05 --T-min 0.8 --T-max 2.4 --T-steps 5 "
           "--jobs 1 --plot " +
           png + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["status"], "ok") << j.dump();
  const auto& best = j["best"];
  EXPECT_LE(best["residual"].get<double>(), 0.03);
  EXPECT_TRUE(std::ifstream(png, std::ios::binary).good());

  auto plan = [&](const std::string& law, double T) {
    char t[48];
    std::snprintf(t, sizeof t, " --T %.17g", T);
    return nlohmann::json::parse(
        cdpr("plan --robot " + user + move + " --law " + law + " --shaper ei --tolerance 0.05 --alpha 0.5 --json" + t)
            .out)["laws"][0];
  };
  const auto again = plan(best["law"].get<std::string>(), best["T"].get<double>());
  EXPECT_EQ(again["status"], "ok");
  double worst = 0.0;
  for (const auto& v : again["residual_amplitude"]) worst = std::max(worst, v.get<double>());
  EXPECT_LE(worst, 0.03);
  EXPECT_NEAR(again["duration"].get<double>(), best["duration"].get<double>(), 1e-9);

  double grid_best = 1e300;
  for (int k = 0; k < 5; ++k) {
    const double T = 0.8 * std::pow(2.4 / 0.8, k / 4.0);
    for (const char* law : {"std", "is"}) {
      const auto l = plan(law, T);
      double res = 0.0;
      for (const auto& v : l["residual_amplitude"]) res = std::max(res, v.get<double>());
      if (l["status"] == "ok" && res <= 0.03) grid_best = std::min(grid_best, l["duration"].get<double>());
    }
  }
  EXPECT_LE(best["duration"].get<double>(), grid_best + 1e-9);
  double previous_duration = 0.0, previous_residual = 1e300;
  for (const auto& p : j["pareto_front"]) {
    EXPECT_GE(p["duration"].get<double>(), previous_duration);
    EXPECT_LT(p["residual"].get<double>(), previous_residual);
    previous_duration = p["duration"].get<double>();
    previous_residual = p["residual"].get<double>();
  }
  // The search space options act: without the unshaped law no front entry is unshaped; a jerk time
  // searched is the one every candidate carries.
  const auto shaped_only =
      nlohmann::json::parse(cdpr("tune --robot " + user + move +
                                 " --max-residual 0.03 --alpha 0.5 --shapers ei --T-steps 4 --no-unshaped "
                                 "--jerk-time 0.1 --jobs 1 --json")
                                .out);
  ASSERT_FALSE(shaped_only["pareto_front"].empty());
  for (const auto& p : shaped_only["pareto_front"]) {
    EXPECT_EQ(p["law"], "is");
    EXPECT_EQ(p["jerk_time"].get<double>(), 0.1);
  }
  // Each remaining option changes what is judged or how: the refinement, the tension minimum, the
  // tension model, the control rate, the tolerances searched.
  const std::string small =
      "tune --robot " + user + move + " --max-residual 0.03 --alpha 0.5 --shapers ei --T-steps 5 --jobs 1 --json";
  const auto plain = nlohmann::json::parse(cdpr(small).out);
  const auto unrefined = nlohmann::json::parse(cdpr(small + " --refine 0").out);
  EXPECT_LT(unrefined["candidates"].get<int>(), plain["candidates"].get<int>());
  EXPECT_GT(unrefined["best"]["duration"].get<double>(), plain["best"]["duration"].get<double>());
  EXPECT_EQ(nlohmann::json::parse(cdpr(small + " --min-tension 6").out)["accepted"], 0);
  EXPECT_NE(nlohmann::json::parse(cdpr(small + " --rigid-cables").out)["best"]["min_tension"],
            plain["best"]["min_tension"]);
  EXPECT_NE(nlohmann::json::parse(cdpr(small + " --rate 1000").out)["best"]["min_tension"],
            plain["best"]["min_tension"]);
  EXPECT_LT(nlohmann::json::parse(cdpr(small + " --tolerances 0.1").out)["candidates"].get<int>(),
            plain["candidates"].get<int>());
  const auto damped = nlohmann::json::parse(cdpr(small + " --dampings 0 0.05").out);
  EXPECT_GT(damped["candidates"].get<int>(), plain["candidates"].get<int>());
  int with_damping = 0;
  for (const auto& p : damped["pareto_front"]) with_damping += p["damping"].get<double>() == 0.05;
  for (const auto& p : plain["pareto_front"]) EXPECT_EQ(p["damping"].get<double>(), 0.0);
  std::printf("tune: %d of %zu front entries designed for damping 0.05\n", with_damping, damped["pareto_front"].size());
  // An impossible bound: no plan, said so, non-zero.
  const CliRun none = cdpr("tune --robot " + user + move +
                           " --max-residual 1e-9 --alpha 0.5 --shapers zvd --T-steps 3 --jobs 1 --json");
  EXPECT_NE(none.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(none.out)["status"], "kRefused");
}

// freq says how each cable runs over its pulley (swivel angle, wrapped arc, exit point, the world
// direction it enters along), so a flipped pulley axis shows: on the user's robot (axes up, the cable
// arriving up the column) the wraps are 90-180 deg; with the axes flipped down they shrink below 60.
TEST(Cli, FreqShowsHowEachCableWraps) {
  const std::string user = test::source_path("tests/data/user_robots/user-3cable-b.yaml");
  const auto j = nlohmann::json::parse(cdpr("freq --robot " + user + " --pose 0.2 -0.5 0.8 0 0 0 --json").out);
  ASSERT_EQ(j["pulleys"].size(), 3u);
  for (const auto& p : j["pulleys"]) {
    EXPECT_EQ(p["enters_along"][2].get<double>(), 1.0);
    EXPECT_GT(p["wrap_deg"].get<double>(), 90.0);
    EXPECT_LT(p["wrap_deg"].get<double>(), 180.0);
    EXPECT_EQ(p["exit_point"].size(), 3u);
  }
  std::ifstream in(user);
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"y: [0, 1, 0], z: [0, 0, 1]", "y: [0, -1, 0], z: [0, 0, -1]"}})
    for (size_t at; (at = yaml.find(from)) != std::string::npos;) yaml.replace(at, from.size(), to);
  const std::string flipped = testing::TempDir() + "cdpr_flipped_pulleys.yaml";
  std::ofstream(flipped) << yaml;
  const auto f = nlohmann::json::parse(cdpr("freq --robot " + flipped + " --pose 0.2 -0.5 0.8 0 0 0 --json").out);
  ASSERT_EQ(f["pulleys"].size(), 3u);
  for (const auto& p : f["pulleys"]) {
    EXPECT_EQ(p["enters_along"][2].get<double>(), -1.0);
    EXPECT_LT(p["wrap_deg"].get<double>(), 60.0);
  }
  EXPECT_NE(cdpr("freq --robot " + user + " --pose 0.2 -0.5 0.8 0 0 0").out.find("enters along (+0.00, +0.00, +1.00)"),
            std::string::npos);
}

// The tension model's options act: by default the robot file's elastic cables (EA 1e5 N, no sim
// section) refuse STD_{T+dT}; --rigid-cables accepts it (the paper's model, 3.85 N on cable 4);
// --ea changes the prediction; --jerk-time lengthens every law by its value.
TEST(Cli, PlanTensionModelAndJerkOptionsAct) {
  const std::string move =
      " --from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --law std-long --json";
  const auto elastic = nlohmann::json::parse(cdpr("plan --robot " + robot("unibo-4cable") + move).out);
  const auto rigid =
      nlohmann::json::parse(cdpr("plan --robot " + robot("unibo-4cable") + move + " --rigid-cables").out);
  const auto stiff = nlohmann::json::parse(cdpr("plan --robot " + robot("unibo-4cable") + move + " --ea 3e5").out);
  const auto smooth =
      nlohmann::json::parse(cdpr("plan --robot " + robot("unibo-4cable") + move + " --jerk-time 0.1").out);
  const auto& e = elastic["laws"][0];
  const auto& r = rigid["laws"][0];
  EXPECT_EQ(e["tension_model"], "elastic");
  EXPECT_EQ(e["status"], "kSlackCable");
  EXPECT_NEAR(e["required_tension"].get<double>(), 3.5, 1e-12);  // 1 N + the 2.5 N margin
  EXPECT_EQ(r["tension_model"], "rigid");
  EXPECT_EQ(r["status"], "ok");
  EXPECT_NEAR(r["min_tension"][3].get<double>(), 3.85, 0.01);
  EXPECT_NEAR(e["min_tension_rigid"][3].get<double>(), 3.85, 0.01);
  EXPECT_GT(stiff["laws"][0]["axial_hz"][0].get<double>(), 1.5 * e["axial_hz"][0].get<double>());
  EXPECT_NE(stiff["laws"][0]["min_tension"][3].get<double>(), e["min_tension"][3].get<double>());
  EXPECT_NEAR(smooth["laws"][0]["duration"].get<double>(), e["duration"].get<double>() + 0.1, 1e-9);
  EXPECT_NEAR(smooth["laws"][0]["jerk_time"].get<double>(), 0.1, 1e-12);
  EXPECT_NE(cdpr("plan --robot " + robot("unibo-4cable") + move + " --ea -5").exit_code, 0);
}

TEST(Cli, FailuresExitNonZeroWithStatusAndError) {
  struct Case {
    std::string args, status;
  };
  const std::string bad = test::source_path("tests/data/bad_robots/07-left-handed-frame.yaml");
  const Case cases[] = {
      {"freq --robot " + robot("unibo-4cable") + " --pose 4 3 -0.5 0 0 0 --json", "kSlackCable"},
      {"freq --robot " + bad + " --pose 1 0 0 0 0 0 --json", "kInvalidRobot"},
      {"freq --robot " + robot("unibo-4cable") + " --lengths 1 2 3 --json", "kInvalidArgument"},
      {"freq --robot " + robot("unibo-4cable") + " --pose 1 0 nan 0 0 0 --json", "kNotFinite"},
      {"freq --robot " + robot("unibo-4cable") + " --pose 1 0 -0.3 0 0 0 --controlled x y y e3 --json",
       "kInvalidArgument"},
      {"path --robot " + robot("unibo-4cable") + " --from 1 0 -0.3 0 0 0 --to 5 4 -0.3 0 0 0 --json", "kSlackCable"},
      {"plan --robot " + robot("unibo-4cable") + " --from 1 -0.2 -0.3 0 0 0 --to 5 4 -0.3 0 0 0 --json", "kSlackCable"},
      {"plan --robot " + robot("unibo-4cable") + " --from 1 -0.2 -0.3 0 0 0 --to 1.2 0 -0.3 0 0 0 --alpha 0.9 --json",
       "kInvalidArgument"},
      {"shaper --freqs 1.0 6.0 --type multi --json", "kInvalidArgument"},
  };
  for (const Case& c : cases) {
    const CliRun r = cdpr(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << c.args << "\n" << r.out;
    EXPECT_EQ(j["status"], c.status) << c.args;
    EXPECT_FALSE(j["error"].get<std::string>().empty());
    EXPECT_EQ(r.out.find("nan"), std::string::npos);
  }
  // The text form puts the error on stderr and still exits non-zero.
  EXPECT_NE(cdpr("freq --robot " + bad + " --pose 1 0 0 0 0 0").exit_code, 0);
}

// Section V: a simulated free oscillation written as a motion-capture CSV, then estimated from the file.
TEST(Cli, ExperimentThenEstimateRecoversTheModelsFrequencies) {
  const std::string csv = testing::TempDir() + "cdpr_experiment.csv";
  std::remove(csv.c_str());
  const CliRun x = cdpr("experiment --robot " + robot("unibo-3cable") + " --pose 1.5 -0.4 -0.5 0 0 0 --ea 1e8 --csv " +
                        csv + " --json");
  ASSERT_EQ(x.exit_code, 0) << x.out;
  const auto jx = nlohmann::json::parse(x.out);
  ASSERT_EQ(jx["frequencies_hz"].size(), 3u);
  EXPECT_EQ(jx["slack_events"], 0);
  for (const char* method : {"pencil", "fft"}) {
    const CliRun e = cdpr("estimate --csv " + csv + " --method " + method + " --max-modes 3 --json");
    ASSERT_EQ(e.exit_code, 0) << e.out;
    const auto j = nlohmann::json::parse(e.out);
    EXPECT_EQ(j["status"], "ok");
    EXPECT_EQ(j["method"], method);
    ASSERT_EQ(j["frequencies_hz"].size(), 3u) << method;
    for (const char* key : {"damping", "amplitudes", "mode_shapes", "uncertainty_hz"})
      EXPECT_EQ(j[key].size(), 3u) << key;
    EXPECT_EQ(j["mode_shapes"][0].size(), 15u);  // 5 markers x 3
    for (int k = 0; k < 3; ++k) {
      const double model = jx["frequencies_hz"][k].get<double>(), est = j["frequencies_hz"][k].get<double>();
      EXPECT_NEAR(est / model, 1.0, std::string(method) == "pencil" ? 2e-3 : 3e-2) << method << " mode " << k + 1;
      if (k > 0) EXPECT_GT(est, j["frequencies_hz"][k - 1].get<double>());
    }
    if (std::string(method) == "fft") EXPECT_TRUE(j["damping"][0].is_null());
  }
  // --max-modes acts.
  const CliRun one = cdpr("estimate --csv " + csv + " --max-modes 1 --json");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  EXPECT_EQ(nlohmann::json::parse(one.out)["frequencies_hz"].size(), 1u);
  // Text.
  const CliRun t = cdpr("estimate --csv " + csv);
  ASSERT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("damping ratio"), std::string::npos) << t.out;
}

// The same experiment as a Vicon Nexus trajectories export with the cameras' gaps and label swaps:
// estimate detects the format, undoes the swaps, fills the short gaps, says so, and finds the modes.
TEST(Cli, ANexusExportWithGapsAndSwapsIsReadAndRepaired) {
  const std::string csv = testing::TempDir() + "cdpr_experiment_nexus.csv";
  std::remove(csv.c_str());
  const CliRun x =
      cdpr("experiment --robot " + robot("unibo-4cable") +
           " --pose 1.2 -0.1 -0.5 0 0 0 --ea 1e8 --format nexus-tab --gaps 30 --swaps 4 --csv " + csv + " --json");
  ASSERT_EQ(x.exit_code, 0) << x.out;
  const auto jx = nlohmann::json::parse(x.out);
  {
    std::ifstream f(csv);
    std::string first;
    std::getline(f, first);
    EXPECT_EQ(first, "Trajectories");
  }
  const CliRun e = cdpr("estimate --csv " + csv + " --max-modes 2 --json");
  ASSERT_EQ(e.exit_code, 0) << e.out;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["format"], "nexus");
  EXPECT_EQ(j["repair"]["swaps"], 4);
  int filled = 0;
  for (const auto& m : j["repair"]["markers"]) {
    EXPECT_FALSE(m["dropped"].get<bool>()) << m["why"];
    filled += m["gaps_filled"].get<int>();
  }
  EXPECT_GE(filled, 20);  // 30 gaps, a few may merge
  ASSERT_EQ(j["frequencies_hz"].size(), 2u);
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(j["frequencies_hz"][k].get<double>() / jx["frequencies_hz"][k].get<double>(), 1.0, 2e-3);
  const CliRun t = cdpr("estimate --csv " + csv);
  ASSERT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("(nexus export)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("4 swap(s) undone"), std::string::npos) << t.out;
}

TEST(Cli, EstimateRefusesABadRecordNamingTheRow) {
  const std::string csv = testing::TempDir() + "cdpr_bad_record.csv";
  {
    std::FILE* f = std::fopen(csv.c_str(), "w");
    std::fprintf(f, "time,x\n");
    for (int k = 0; k < 200; ++k)
      std::fprintf(f, k == 120 ? "%.2f,1.0,2.0\n" : "%.2f,%.6f\n", 0.01 * k, std::sin(0.2 * k));
    std::fclose(f);
  }
  const CliRun e = cdpr("estimate --csv " + csv + " --json");
  EXPECT_NE(e.exit_code, 0);
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["status"], "kInvalidArgument");
  EXPECT_NE(j["error"].get<std::string>().find("row 121"), std::string::npos) << j["error"];
}

// Issue 43: a hand-excited record (4 pushes) as a Nexus export with gaps, cut into its free decays:
// every push found (its release never before the hand let go), the robot's two modes at small
// amplitude, each within 4σ of the plant's linearised frequency.
TEST(Cli, EstimateDecaysFindsThePushesAndTheTwoModesAtSmallAmplitude) {
  const std::string csv = testing::TempDir() + "cdpr_pushed.csv";
  const CliRun x = cdpr("experiment --robot " + robot("unibo-4cable") + " --pose 1.2 -0.1 -0.5 0 0 0 --pushes 4 " +
                        "--displacement-mm 3 --format nexus --gaps 10 --seed 3 --json --csv " + csv);
  ASSERT_EQ(x.exit_code, 0) << x.out;
  const auto jx = nlohmann::json::parse(x.out);
  ASSERT_EQ(jx["pushes"].size(), 4u);
  ASSERT_EQ(jx["plant_hz"].size(), 2u);
  const CliRun e = cdpr("estimate --csv " + csv + " --decays --robot " + robot("unibo-4cable") + " --json");
  ASSERT_EQ(e.exit_code, 0) << e.out;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["format"], "nexus");
  ASSERT_EQ(j["pushes"].size(), 4u) << e.out;
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_GE(j["pushes"][k]["release"].get<double>(), jx["pushes"][k]["release"].get<double>()) << k;
    EXPECT_LE(j["pushes"][k]["release"].get<double>(), jx["pushes"][k]["release"].get<double>() + 0.5) << k;
  }
  ASSERT_EQ(j["modes"].size(), 2u) << e.out;
  for (std::size_t m = 0; m < 2; ++m) {
    const double f = j["modes"][m]["frequency_hz"], sigma = j["modes"][m]["sigma_hz"], plant = jx["plant_hz"][m];
    EXPECT_NEAR(f, plant, 4.0 * sigma) << m;
    EXPECT_LT(sigma, 1e-3 * plant) << m;
  }
  const CliRun t = cdpr("estimate --csv " + csv + " --decays --robot " + robot("unibo-4cable"));
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("4 push(es) found"), std::string::npos) << t.out;
}

TEST(Cli, CampaignTabulatesBothMethodsAndPlotsFig5) {
  const std::string png = testing::TempDir() + "cdpr_campaign.png";
  std::remove(png.c_str());
  const std::string rows = testing::TempDir() + "cdpr_campaign_rows.json";
  const CliRun r = cdpr("campaign --robot " + robot("unibo-4cable") + " --equilibria 3 --ea 1e8 --json --plot " + png +
                        " --experiments-out " + rows);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["robots"].size(), 1u);
  const auto& rb = j["robots"][0];
  EXPECT_EQ(rb["cases"].size(), 3u);
  ASSERT_EQ(rb["modes"].size(), 2u);
  for (const auto& m : rb["modes"]) {
    EXPECT_EQ(m["pencil"]["found"], 3);
    EXPECT_LT(m["pencil"]["max_error_pct"].get<double>(), 0.25);
  }
  std::FILE* f = std::fopen(png.c_str(), "rb");
  ASSERT_NE(f, nullptr) << "no PNG";
  unsigned char sig[4] = {};
  EXPECT_EQ(std::fread(sig, 1, 4, f), 4u);
  std::fclose(f);
  EXPECT_EQ(sig[1], 'P');
  // The estimates as experiments: cdpr ident reads them.
  std::ifstream in(rows);
  const auto jr = nlohmann::json::parse(in);
  ASSERT_EQ(jr["rows"].size(), 3u);
  EXPECT_EQ(jr["rows"][0]["l"].size(), 4u);
  EXPECT_EQ(jr["rows"][0]["f_exp"].size(), 2u);
  const CliRun id = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + rows + " --params com --json");
  EXPECT_EQ(id.exit_code, 0) << id.out;
}

// --cables: the 4-cable file with cables 1 and 3 is the 2-cable robot.
TEST(Cli, CablesSelectsTheAttachedSubset) {
  const CliRun a = cdpr("freq --robot " + robot("unibo-4cable") + " --cables 1 3 --pose 0.83 -0.54 -0.67 0 0 0 --json");
  const CliRun b = cdpr("freq --robot " + robot("unibo-2cable") + " --pose 0.83 -0.54 -0.67 0 0 0 --json");
  ASSERT_EQ(a.exit_code, 0) << a.out;
  ASSERT_EQ(b.exit_code, 0) << b.out;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  ASSERT_EQ(ja["frequencies_hz"].size(), 4u);
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR(ja["frequencies_hz"][k].get<double>(), jb["frequencies_hz"][k].get<double>(), 1e-9);
  const CliRun p = cdpr("path --robot " + robot("unibo-4cable") +
                        " --cables 1 2 3 --from 1.0 -0.4 -0.5 0 0 0 --to 1.4 -0.3 -0.5 0 0 0 --samples 5 --json");
  ASSERT_EQ(p.exit_code, 0) << p.out;
  EXPECT_EQ(nlohmann::json::parse(p.out)["samples"][0]["frequencies_hz"].size(), 3u);
  const CliRun bad =
      cdpr("freq --robot " + robot("unibo-4cable") + " --cables 1 7 --pose 0.83 -0.54 -0.67 0 0 0 --json");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(nlohmann::json::parse(bad.out)["error"].get<std::string>().find("no cable '7'"), std::string::npos)
      << bad.out;
}

// Experiments made with a known robot (the file's with its centre of mass 1 cm off): cdpr freq gives
// the truth's lengths and frequencies at nine poses over the three architectures. `tag` keeps the files
// of tests that run at the same time apart.
std::pair<std::string, nlohmann::json> ident_experiments(const std::string& tag) {
  const std::string dir = testing::TempDir() + tag;
  // Experiments from the file's robot with its centre of mass moved: cdpr freq gives the truth.
  const std::string truth = dir + "cdpr_ident_truth.yaml";
  {
    std::ifstream in(robot("unibo-4cable"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "com: [0.002, -0.002, 0.200]";
    EXPECT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), "com: [0.012, -0.002, 0.215]");
    std::ofstream(truth) << text;
  }
  const std::vector<std::pair<std::string, std::string>> poses = {
      {"1 2 3 4", "1.0 -0.2 -0.4 0 0 0.05"}, {"1 2 3 4", "1.4 -0.5 -0.5 0 0 -0.05"}, {"1 2 3 4", "0.8 0.1 -0.3 0 0 0"},
      {"1 2 3", "1.2 -0.4 -0.5 0 0 0"},      {"1 2 3", "1.6 -0.6 -0.4 0 0 0"},       {"1 2 3", "1.3 -0.5 -0.6 0 0 0"},
      {"1 3", "0.9 -0.3 -0.6 0 0 0"},        {"1 3", "1.3 -0.1 -0.5 0 0 0"},         {"1 3", "1.1 -0.2 -0.7 0 0 0"}};
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [cables, pose] : poses) {
    const CliRun f = cdpr("freq --robot " + truth + " --cables " + cables + " --pose " + pose + " --json");
    EXPECT_EQ(f.exit_code, 0) << f.out;
    const auto j = nlohmann::json::parse(f.out);
    nlohmann::json names = nlohmann::json::array();
    std::istringstream ss(cables);
    std::string c;
    while (ss >> c) names.push_back(c);
    rows.push_back({{"cables", names}, {"l", j["lengths"]}, {"f_exp", j["frequencies_hz"]}});
  }
  const std::string experiments = dir + "cdpr_ident_experiments.json";
  std::ofstream(experiments) << nlohmann::json{{"rows", rows}}.dump();
  return {experiments, rows};
}

// cdpr ident on those experiments, then cdpr freq on the identified file predicts what ident fitted.
TEST(Cli, IdentWritesARobotThatFreqLoadsAndReportsSigma) {
  const std::string dir = testing::TempDir();
  const auto [experiments, rows] = ident_experiments("writes_");
  const std::string out = dir + "cdpr_ident_out.yaml";
  std::remove(out.c_str());
  const CliRun r = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + experiments +
                        " --params com --sigma-f 0.001 --prior-scale 100 --out " + out + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["termination"], "CONVERGENCE");
  ASSERT_EQ(j["parameters"].size(), 3u);
  EXPECT_NEAR(j["parameters"][0]["value"].get<double>(), 0.012, 1e-4);
  EXPECT_NEAR(j["parameters"][2]["value"].get<double>(), 0.215, 1e-4);
  EXPECT_TRUE(j["parameters"][0]["sigma"].is_number());
  for (const char* key : {"correlation", "singular_values", "weakest_direction", "final_cost", "chi2_reduced"})
    EXPECT_TRUE(j.contains(key)) << key;
  // The identified file predicts the truth's frequencies at a row's lengths.
  std::string lengths;
  for (const auto& l : rows[3]["l"]) lengths += " " + std::to_string(l.get<double>());
  const CliRun f = cdpr("freq --robot " + out + " --cables 1 2 3 --lengths" + lengths + " --json");
  ASSERT_EQ(f.exit_code, 0) << f.out;
  const auto jf = nlohmann::json::parse(f.out);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(jf["frequencies_hz"][k].get<double>(), rows[3]["f_exp"][k].get<double>(), 2e-4);
  // A run that does not converge says so, exits non-zero and writes nothing.
  const std::string none = dir + "cdpr_ident_none.yaml";
  std::remove(none.c_str());
  const CliRun n = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + experiments +
                        " --params com,inertia --max-iterations 1 --out " + none + " --json");
  EXPECT_NE(n.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(n.out)["status"], "kNoConvergence") << n.out;
  EXPECT_FALSE(std::ifstream(none).good());
  // Bad experiments name the row.
  std::ofstream(dir + "cdpr_ident_bad.json") << R"({"rows": [{"cables": [1, 2], "l": [1.0], "f_exp": [1.0]}]})";
  const CliRun b =
      cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + dir + "cdpr_ident_bad.json --json");
  EXPECT_NE(b.exit_code, 0);
  EXPECT_NE(nlohmann::json::parse(b.out)["error"].get<std::string>().find("row 1"), std::string::npos) << b.out;
}

// The encoder-zero trap: lengths measured through the old zeros are the offsets short on the
// identified robot, whose zeros hold them. cdpr ident writes the experiments again with the lengths
// re-expressed through --out's zeros: cdpr freq on the identified robot at those predicts the
// truth's frequencies; at the old lengths it does not.
TEST(Cli, IdentWritesTheRowsThroughTheNewEncoderZeros) {
  const std::string dir = testing::TempDir() + "zeros_";
  auto [experiments, rows] = ident_experiments("zeros_");
  // The truth's encoder zeros are off: what the drives reported is the true length minus δ.
  const double delta[4] = {0.004, 0.0, -0.003, 0.002};
  const std::map<std::string, int> index = {{"1", 0}, {"2", 1}, {"3", 2}, {"4", 3}};
  for (auto& row : rows)
    for (std::size_t c = 0; c < row["cables"].size(); ++c)
      row["l"][c] = row["l"][c].get<double>() - delta[index.at(row["cables"][c].get<std::string>())];
  std::ofstream(experiments) << nlohmann::json{{"rows", rows}}.dump();
  const std::string out = dir + "identified.yaml", rows_out = dir + "identified.experiments.json";
  std::remove(out.c_str());
  std::remove(rows_out.c_str());
  const CliRun r = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + experiments +
                        " --params com,offsets --sigma-f 0.0005 --prior-scale 100 --out " + out + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["out_experiments"], rows_out);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(j["length_offsets"][i].get<double>(), delta[i], 5e-4) << "cable " << i + 1;
  std::ifstream in(rows_out);
  ASSERT_TRUE(in.good()) << rows_out;
  const nlohmann::json again = nlohmann::json::parse(in);
  ASSERT_EQ(again["rows"].size(), rows.size());
  EXPECT_NE(again["lengths_map"].get<std::string>().find(out), std::string::npos);
  const auto freq_at = [&](const nlohmann::json& l, const std::string& cables) {
    std::string lengths;
    for (const auto& v : l) {
      char b[32];
      std::snprintf(b, sizeof b, " %.9f", v.get<double>());
      lengths += b;
    }
    const CliRun f = cdpr("freq --robot " + out + " --cables " + cables + " --lengths" + lengths + " --json");
    EXPECT_EQ(f.exit_code, 0) << f.out;
    return nlohmann::json::parse(f.out)["frequencies_hz"];
  };
  double through_new = 0.0, through_old = 0.0;
  for (const std::size_t k : {3u, 6u}) {  // a 3-cable and a 2-cable row (they sense the lengths)
    std::string cables;
    for (const auto& c : rows[k]["cables"]) cables += " " + c.get<std::string>();
    const auto f_new = freq_at(again["rows"][k]["l"], cables), f_old = freq_at(rows[k]["l"], cables);
    for (std::size_t q = 0; q < rows[k]["f_exp"].size(); ++q) {
      const double truth = rows[k]["f_exp"][q].get<double>();
      through_new = std::max(through_new, std::abs(f_new[q].get<double>() - truth) / truth);
      through_old = std::max(through_old, std::abs(f_old[q].get<double>() - truth) / truth);
    }
  }
  EXPECT_LT(through_new, 1e-3) << "the re-expressed lengths on the identified robot give the truth";
  EXPECT_GT(through_old, 3.0 * through_new) << "the old lengths on the identified robot do not";
  // --out-experiments names the file itself.
  const std::string named = dir + "named-rows.json";
  std::remove(named.c_str());
  const std::string out2 = dir + "identified2.yaml";
  const CliRun r2 = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + experiments +
                         " --params com,offsets --sigma-f 0.0005 --prior-scale 100 --out " + out2 +
                         " --out-experiments " + named + " --json");
  ASSERT_EQ(r2.exit_code, 0) << r2.out;
  EXPECT_EQ(nlohmann::json::parse(r2.out)["out_experiments"], named);
  EXPECT_TRUE(std::ifstream(named).good());
}

// Every option of `cdpr experiment` acts: the record's length and rate, the noise, the release size,
// the seed, lengths instead of a pose.
TEST(Cli, ExperimentOptionsAct) {
  const std::string dir = testing::TempDir();
  auto record = [&](const std::string& name, const std::string& opts) {
    const std::string csv = dir + name;
    const CliRun r = cdpr("experiment --robot " + robot("unibo-2cable") + " --csv " + csv + " " + opts);
    EXPECT_EQ(r.exit_code, 0) << "experiment --robot " + robot("unibo-2cable") + " --csv " + csv + " " + opts << "\n"
                              << r.out;
    std::ifstream in(csv);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  };
  const CliRun f = cdpr("freq --robot " + robot("unibo-2cable") + " --pose 0.9 -0.3 -0.6 0 0 0 --json");
  ASSERT_EQ(f.exit_code, 0) << f.out;
  std::string lengths;
  const auto jf = nlohmann::json::parse(f.out);  // (not a temporary in the range-for: it would dangle)
  for (const auto& l : jf["lengths"]) lengths += " " + std::to_string(l.get<double>());
  const auto a =
      record("e_a.csv", "--lengths" + lengths + " --duration 4 --rate 50 --noise-mm 0 --displacement-mm 0.5 --seed 3");
  ASSERT_EQ(a.size(), 1u + 201u);  // header + 4 s at 50 Hz
  EXPECT_EQ(a[2].substr(0, a[2].find(',')), "0.020000");
  // Largest marker excursion from its first sample: the release size (no noise).
  double largest = 0.0;
  std::vector<double> first;
  for (std::size_t k = 1; k < a.size(); ++k) {
    std::vector<double> v;
    std::stringstream ss(a[k]);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    if (k == 1) first = v;
    for (std::size_t c = 1; c < v.size(); ++c) largest = std::max(largest, std::fabs(v[c] - first[c]));
  }
  EXPECT_GT(largest, 0.5e-3);  // from +0.5 to about −0.5 mm
  EXPECT_LT(largest, 1.2e-3);
  EXPECT_EQ(
      record("e_b.csv", "--lengths" + lengths + " --duration 4 --rate 50 --noise-mm 0 --displacement-mm 0.5 --seed 3"),
      a);
  EXPECT_NE(
      record("e_c.csv", "--lengths" + lengths + " --duration 4 --rate 50 --noise-mm 0 --displacement-mm 0.5 --seed 4"),
      a);
  EXPECT_NE(record("e_d.csv",
                   "--lengths" + lengths + " --duration 4 --rate 50 --noise-mm 0.2 --displacement-mm 0.5 --seed 3"),
            a);
  const CliRun bad = cdpr("experiment --robot " + robot("unibo-2cable") + " --lengths" + lengths +
                          " --guess 0 0 nan 0 0 0 --csv " + dir + "e_e.csv --json");
  EXPECT_NE(bad.exit_code, 0);
}

// ident's --folds and --seed (the cross-validation), --huber and --sigma-rel change the fit; check --json.
TEST(Cli, IdentCrossValidationAndWeightsAct) {
  const std::string dir = testing::TempDir();
  const std::string experiments = ident_experiments("cv_").first;
  auto ident = [&](const std::string& opts) {
    const CliRun r = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + experiments +
                          " --params com --json " + opts);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return nlohmann::json::parse(r.out);
  };
  const auto cv1 = ident("--folds 3 --seed 1"), cv2 = ident("--folds 3 --seed 2");
  ASSERT_TRUE(cv1.contains("cross_validation"));
  EXPECT_EQ(cv1["cross_validation"]["folds"], 3);
  EXPECT_EQ(cv1["cross_validation"]["fold_of"].size(), 9u);
  EXPECT_NE(cv1["cross_validation"]["fold_of"], cv2["cross_validation"]["fold_of"]);
  EXPECT_FALSE(ident("").contains("cross_validation"));
  const double plain = ident("")["final_cost"].get<double>();
  EXPECT_NE(ident("--huber 0.5")["final_cost"].get<double>(), plain);
  EXPECT_NE(ident("--sigma-rel 0.01")["final_cost"].get<double>(), plain);
  const CliRun c = cdpr("check --robot " + robot("unibo-4cable") + " --json");
  ASSERT_EQ(c.exit_code, 0) << c.out;
  EXPECT_EQ(nlohmann::json::parse(c.out)["cables"], 4);
}

// ident --nested-folds: the choice of every outer fold (made on its training rows: the held-out rows
// are named and are not among them) and the figures in JSON; --select's choice is what the fit written
// uses. The rows are from a robot whose centre of mass alone is off: com is chosen, gravity is not.
TEST(Cli, IdentNestedFoldsReportsTheChoicePerFold) {
  const std::string experiments = ident_experiments("nested_").first;
  const CliRun r = cdpr("ident --robot " + robot("unibo-4cable") + " --experiments " + experiments +
                        " --params com,gravity --nested-folds 3 --inner-folds 2 --prior-scales 1,4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("nested_cross_validation")) << r.out;
  const auto& n = j["nested_cross_validation"];
  EXPECT_EQ(n["folds"], 3);
  EXPECT_EQ(n["inner_folds"], 2);
  EXPECT_EQ(n["criterion"], "mean+max");
  ASSERT_EQ(n["selections"].size(), 3u);
  for (const auto& f : n["selections"]) {
    EXPECT_EQ(f["tiers"], nlohmann::json::array({"com"})) << f.dump();
    EXPECT_EQ(f["inner_rows"].get<int>() + static_cast<int>(f["held_out_rows"].size()), 9);
    for (const auto& row : f["held_out_rows"])
      EXPECT_EQ(n["fold_of"][row.get<int>() - 1].get<int>() + 1, f["fold"].get<int>());
  }
  ASSERT_EQ(n["architectures"].size(), 3u);
  EXPECT_LT(n["mean_identified_pct"].get<double>(), n["mean_initial_pct"].get<double>());
  EXPECT_LT(n["max_identified_pct"].get<double>(), n["max_initial_pct"].get<double>());
  EXPECT_EQ(j["selection"]["tiers"], nlohmann::json::array({"com"}));
  ASSERT_EQ(j["parameters"].size(), 3u);  // the fit written: the com alone
  EXPECT_EQ(j["parameters"][0]["name"], "com.x");
}

TEST(Cli, PlanTakesTheAttachedCables) {
  const CliRun r = cdpr("plan --robot " + robot("unibo-4cable") +
                        " --cables 1 2 3 --from 1.2 -0.4 -0.5 0 0 0 --to 1.5 -0.2 -0.5 0 0 0 --json");
  ASSERT_LT(r.exit_code, 3) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j["laws"].empty()) << r.out;
  EXPECT_EQ(j["laws"][0]["min_tension"].size(), 3u);
}

}  // namespace
}  // namespace cdpr
