// Robot files: the shipped ones load; every defective one is refused naming the file, the key and
// the reason; writing and reading back is exact.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <sstream>
#include <regex>
#include <fstream>

#include <cmath>
#include <dirent.h>
#include <set>
#include <string>

#include "cdpr/host/config/robot_file.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct BadFile {
  const char* file;
  const char* key;
  const char* reason;
};

const BadFile kBadFiles[] = {
    {"01-missing-mass.yaml", "platform.mass", "missing"},
    {"02-unknown-top-key.yaml", "colour", "unknown key"},
    {"03-unknown-cable-key.yaml", "cables[1].pulleys", "unknown key (did you mean 'pulley'?)"},
    {"04-short-vector.yaml", "cables[0].attachment", "expected a list of 3 numbers, got 2"},
    {"05-non-unit-axis.yaml", "cables[2].pulley.x", "not a unit vector"},
    {"06-non-orthogonal-frame.yaml", "cables[0].pulley.y", "not orthogonal"},
    {"07-left-handed-frame.yaml", "cables[0].pulley.z", "left-handed"},
    {"08-inertia-not-spd.yaml", "platform.inertia_com", "not positive definite"},
    {"09-inertia-not-symmetric.yaml", "platform.inertia_com", "not symmetric"},
    {"10-inertia-not-physical.yaml", "platform.inertia_com", "triangle inequality"},
    {"11-negative-mass.yaml", "platform.mass", "must be positive"},
    {"12-mass-not-a-number.yaml", "platform.mass", "expected a number"},
    {"13-one-cable.yaml", "cables", "2 to 5 cables"},
    {"14-six-cables.yaml", "cables", "2 to 5 cables"},
    {"15-nan-pulley.yaml", "cables[1].pulley.d", "not finite"},
    {"16-coincident-pulleys.yaml", "cables[1].pulley.d", "coincides"},
    {"17-zero-radius.yaml", "cables[3].pulley.radius", "must be positive"},
    {"18-duplicate-node-id.yaml", "cables[2].winch.node_id", "used by an earlier cable"},
    {"19-bad-winch-sign.yaml", "cables[0].winch.sign", "+1 or -1"},
    {"20-winch-missing-key.yaml", "cables[0].winch.drum_radius", "missing"},
    {"21-bad-angles.yaml", "angles", "expected 'xyz' or 'zyx'"},
    {"22-not-yaml.yaml", "", "not valid YAML"},
    {"23-infinite-gravity.yaml", "gravity", "not finite"},
    {"24-matrix-row-short.yaml", "platform.inertia_com[1]", "expected a list of 3 numbers"},
    {"25-sim-negative-ea.yaml", "sim.ea", "must be positive"},
    {"26-sim-unknown-key.yaml", "sim.stiffness", "unknown key"},
    {"27-sim-damping-ratio.yaml", "sim.cable_damping", "[0, 1)"},
    {"28-sim-platform-damping.yaml", "sim.platform_damping.angular", ">= 0"},
    {"29-negative-following-error.yaml", "cables[0].winch.following_error", "must be a positive length"},
    // Issue 20: files that passed and lied.
    {"30-following-error-50.yaml", "cables[0].winch.following_error", "over 10 % of the cable's range"},
    {"31-following-error-1e308.yaml", "cables[0].winch.following_error", "over 10 % of the cable's range"},
    {"32-gear-ratio-1e300.yaml", "cables[0].winch.gear_ratio", "within 0.001 .. 10000"},
    {"33-duplicate-mass.yaml", "platform.mass", "given twice (lines 6 and 7)"},
    {"34-mass-1e308.yaml", "platform.mass", "at most 10000 kg"},
    {"35-pulley-1e300.yaml", "cables[1].pulley.d", "more than 1000 m from the origin"},
    {"36-counts-overflow.yaml", "cables[0].winch.counts_per_rev", "32-bit"},
    {"37-duplicate-pulley-key.yaml", "cables[1].pulley.radius", "given twice"},
    {"38-drum-radius-millimetres.yaml", "cables[0].winch.drum_radius", "0.0001 .. 5 m"},
    {"40-unsupported-quick-stop-option.yaml", "cables[0].winch.quick_stop_option", "1 is not supported: 6"},
    {"41-unsupported-fault-reaction.yaml", "cables[0].winch.fault_reaction", "3 is not supported: 2"},
    // Issue 24: a misspelt key names the nearest known one.
    {"42-misspelt-pulley.yaml", "cables[2].puley", "unknown key (did you mean 'pulley'?)"},
    // Issue 21: the simulated drives' torque sensing.
    {"43-sim-drives-rated-torque.yaml", "sim.drives.rated_torque", "in (0, 1e4] N m"},
    {"44-sim-drives-unknown-key.yaml", "sim.drives.rated_torgue", "did you mean 'rated_torque'?"},
};

class BadRobotFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadRobotFile, IsRefusedNamingFileKeyAndReason) {
  const std::string path = test::source_path(std::string("tests/data/bad_robots/") + GetParam().file);
  const host::Result<host::RobotFile> r = host::load_robot_file(path);
  ASSERT_FALSE(r) << path << " was accepted";
  EXPECT_EQ(r.error().status, Status::kInvalidRobot);
  // "file: key: reason" (no key when the file as a whole is at fault).
  const std::string m = r.error().message;
  const std::string head = path + ": " + (*GetParam().key ? std::string(GetParam().key) + ": " : std::string());
  ASSERT_EQ(m.rfind(head, 0), 0u) << m;
  EXPECT_NE(m.find(GetParam().reason, head.size()), std::string::npos) << m;
}

INSTANTIATE_TEST_SUITE_P(Files, BadRobotFile, ::testing::ValuesIn(kBadFiles), [](const auto& info) {
  std::string n = info.param.file;
  n = n.substr(0, n.size() - 5);
  for (char& c : n)
    if (c == '-') c = '_';
  return "f" + n;
});

// Every file in the folder has a row above (a new defect file cannot go untested).
TEST(BadRobotFiles, EveryFileIsInTheTable) {
  std::set<std::string> listed;
  for (const BadFile& b : kBadFiles) listed.insert(b.file);
  DIR* dir = opendir(test::source_path("tests/data/bad_robots").c_str());
  ASSERT_NE(dir, nullptr);
  int files = 0;
  while (dirent* e = readdir(dir)) {
    const std::string name = e->d_name;
    if (name.size() < 5 || name.substr(name.size() - 5) != ".yaml") continue;
    EXPECT_TRUE(listed.count(name)) << name;
    ++files;
  }
  closedir(dir);
  EXPECT_EQ(files, static_cast<int>(listed.size()));
  EXPECT_GE(files, 15);
}

TEST(RobotFile, MissingFileIsNamed) {
  const host::Result<host::RobotFile> r = host::load_robot_file("/nonexistent/robot.yaml");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "/nonexistent/robot.yaml: cannot be opened");
}

TEST(RobotFile, ShippedRobotsLoad) {
  for (const char* name : {"unibo-4cable", "unibo-3cable", "unibo-2cable"}) {
    const Robot r = test::load_robot(name);
    EXPECT_EQ(std::string(r.name), name);
    EXPECT_TRUE(validate_robot(r).ok());
  }
  const Robot r4 = test::load_robot("unibo-4cable");
  const Robot r3 = test::load_robot("unibo-3cable");
  const Robot r2 = test::load_robot("unibo-2cable");
  EXPECT_EQ(r4.n, 4);
  EXPECT_EQ(r3.n, 3);
  EXPECT_EQ(r2.n, 2);
  // The 2-cable robot is cables 1 and 3 of the 4-cable one, the 3-cable robot cables 1-3.
  EXPECT_EQ(r2.cables[1].d, r4.cables[2].d);
  EXPECT_EQ(std::string(r2.cables[1].name), "3");
  EXPECT_EQ(r3.cables[2].attachment, r4.cables[2].attachment);
  // Table 1: swivel axes z = −i, −j, i, j.
  EXPECT_EQ(r4.cables[0].z, Vec3<double>(-1, 0, 0));
  EXPECT_EQ(r4.cables[1].z, Vec3<double>(0, -1, 0));
  EXPECT_EQ(r4.cables[2].z, Vec3<double>(1, 0, 0));
  EXPECT_EQ(r4.cables[3].z, Vec3<double>(0, 1, 0));
  EXPECT_DOUBLE_EQ(r4.mass, 8.0);
  EXPECT_DOUBLE_EQ(r4.inertia_com(2, 2), 0.2602);
}

// The optional sim section sets the plant; absent, the defaults hold and has_sim says so.
// Drive settings matter only to the bus: a cable without a winch entry loads with the defaults and a
// distinct node id, and the result says so (winch-controller refuses real drives for it).
TEST(RobotFile, AWinchEntryIsOptional) {
  const host::Result<host::RobotFile> r =
      host::load_robot_file(test::source_path("tests/data/robot_without_winch_entry.yaml"));
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(r->winch_given);
  EXPECT_EQ(r->robot.cables[3].winch.node_id, 4);
  EXPECT_EQ(r->robot.cables[3].winch.counts_per_rev, 4096);
  const host::Result<host::RobotFile> full =
      host::load_robot_file(test::source_path("targets/robots/unibo-4cable.yaml"));
  ASSERT_TRUE(full) << full.error().message;
  EXPECT_TRUE(full->winch_given);
  EXPECT_TRUE(full->warnings.empty());
}

// A name longer than the firmware's record is the user's: kept, shortened there, with a warning.
// Unit slips (a file in millimetres, a mass in grams) load, with warnings that name the key.
TEST(RobotFile, LongNamesAndUnitSlipsWarn) {
  std::ifstream in(test::source_path("targets/robots/unibo-4cable.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string long_name = "name: \"the cable robot of our laboratory, second floor\"";
  std::string renamed = std::regex_replace(yaml, std::regex("name: unibo-4cable"), long_name);
  host::Result<host::RobotFile> r = host::parse_robot_yaml(renamed, "<string>");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_STREQ(r->robot.name, "the cable robot of our laborato");
  ASSERT_EQ(r->warnings.size(), 1u);
  EXPECT_NE(r->warnings[0].find("name: longer than 31 characters"), std::string::npos) << r->warnings[0];

  // Centimetres: every pulley point a hundred times too far, a mass in grams: loads, with warnings.
  std::string mm = yaml;
  const std::regex d("d: \\[([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\\]");
  mm = std::regex_replace(mm, d, "d: [$1e2, $2e2, $3e2]");
  mm = std::regex_replace(mm, std::regex("mass: ([0-9.]+)"), "mass: $1e3");
  r = host::parse_robot_yaml(mm, "<string>");
  ASSERT_TRUE(r) << r.error().message;
  std::string all;
  for (const auto& w : r->warnings) all += w + "\n";
  EXPECT_NE(all.find("cables[0].pulley.d:"), std::string::npos) << all;
  EXPECT_NE(all.find("millimetres"), std::string::npos) << all;
  EXPECT_NE(all.find("platform.mass:"), std::string::npos) << all;
  // Millimetres put the pulleys over 1000 m away: beyond the plausibility bound, refused (issue 20).
  const host::Result<host::RobotFile> refused =
      host::parse_robot_yaml(std::regex_replace(yaml, d, "d: [$1e3, $2e3, $3e3]"), "<string>");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("pulley.d: is more than 1000 m from the origin (millimetres?)"),
            std::string::npos)
      << refused.error().message;
}

TEST(RobotFile, SimSectionSetsThePlant) {
  const host::Result<host::RobotFile> plain =
      host::load_robot_file(test::source_path("targets/robots/unibo-4cable.yaml"));
  ASSERT_TRUE(plain);
  EXPECT_FALSE(plain->has_sim);
  EXPECT_EQ(plain->sim.ea, host::PlantSettings{}.ea);
  std::string text = host::robot_to_yaml(plain->robot);
  text += "sim: {ea: 2.5e6, cable_damping: 0.1, platform_damping: {angular: 0.02}}\n";
  const host::Result<host::RobotFile> r = host::parse_robot_yaml(text, "<with sim>");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->has_sim);
  EXPECT_EQ(r->sim.ea, 2.5e6);
  EXPECT_EQ(r->sim.cable_damping, 0.1);
  EXPECT_EQ(r->sim.linear_damping, host::PlantSettings{}.linear_damping);  // absent: the default
  EXPECT_EQ(r->sim.angular_damping, 0.02);
}

TEST(RobotFile, WriteReadRoundTripIsExact) {
  Robot r = test::load_robot("unibo-4cable");
  r.wrench.force = Vec3<double>(1.0 / 3.0, -2.0, 0.1);
  r.wrench.point = Vec3<double>(0.1, std::sqrt(2.0), 0.0);
  r.wrench.moment = Vec3<double>(0.0, 0.0, 1e-7);
  r.angles = AngleConvention::kZyx;
  r.cables[1].winch.sign = -1;
  r.cables[1].winch.length_offset = 0.123456789012345;
  const host::Result<host::RobotFile> back = host::parse_robot_yaml(host::robot_to_yaml(r), "<round trip>");
  ASSERT_TRUE(back) << back.error().message;
  const Robot& b = back->robot;
  EXPECT_EQ(b.n, r.n);
  EXPECT_EQ(b.angles, r.angles);
  EXPECT_EQ(b.wrench.force, r.wrench.force);
  EXPECT_EQ(b.wrench.point, r.wrench.point);
  EXPECT_EQ(b.wrench.moment, r.wrench.moment);
  EXPECT_EQ(b.inertia_com, r.inertia_com);
  for (int i = 0; i < r.n; ++i) {
    EXPECT_EQ(b.cables[i].d, r.cables[i].d);
    EXPECT_EQ(b.cables[i].z, r.cables[i].z);
    EXPECT_EQ(b.cables[i].winch.sign, r.cables[i].winch.sign);
    EXPECT_EQ(b.cables[i].winch.length_offset, r.cables[i].winch.length_offset);
  }
}

// Validation in lib/ refuses what the file loader would, so robots built in code are held to the
// same rules.
TEST(RobotValidation, RefusesInCodeRobots) {
  Robot r = test::load_robot("unibo-3cable");
  r.n = 6;
  EXPECT_EQ(validate_robot(r).status, Status::kInvalidRobot);
  r = test::load_robot("unibo-3cable");
  r.cables[1].attachment = r.cables[0].attachment;
  const RobotError e = validate_robot(r);
  EXPECT_EQ(e.cable, 1);
  EXPECT_STREQ(e.key, "attachment");
  r = test::load_robot("unibo-3cable");
  r.gravity.setZero();
  EXPECT_STREQ(validate_robot(r).key, "gravity");
}

}  // namespace

// Names with quotes, backslashes, colons and '#' read back as written (the robot-file fuzzer found a
// cable name with '"' that robot_to_yaml wrote unescaped).
TEST(RobotFile, NamesWithQuotesRoundTrip) {
  Robot r = test::load_robot("unibo-4cable");
  std::snprintf(r.name, kNameCapacity, "%s", "lab: \"east\" # 2");
  std::snprintf(r.cables[0].name, kNameCapacity, "%s", "w\\1\"");
  std::snprintf(r.cables[1].name, kNameCapacity, "%s", "2: left");
  const host::Result<host::RobotFile> back = host::parse_robot_yaml(host::robot_to_yaml(r), "<round trip>");
  ASSERT_TRUE(back) << back.error().message << "\n" << host::robot_to_yaml(r);
  EXPECT_STREQ(back->robot.name, r.name);
  EXPECT_STREQ(back->robot.cables[0].name, r.cables[0].name);
  EXPECT_STREQ(back->robot.cables[1].name, r.cables[1].name);
}

// robot_to_yaml with the sim section: a file that had one keeps it (cdpr ident's --out).
TEST(RobotFile, SimSectionRoundTrips) {
  const Robot r = test::load_robot("unibo-4cable");
  host::PlantSettings sim;
  sim.ea = 3.5e5;
  sim.cable_damping = 0.07;
  sim.linear_damping = 0.9;
  sim.angular_damping = 0.002;
  const host::Result<host::RobotFile> back = host::parse_robot_yaml(host::robot_to_yaml(r, &sim), "<round trip>");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->has_sim);
  EXPECT_EQ(back->sim.ea, sim.ea);
  EXPECT_EQ(back->sim.cable_damping, sim.cable_damping);
  EXPECT_EQ(back->sim.linear_damping, sim.linear_damping);
  EXPECT_EQ(back->sim.angular_damping, sim.angular_damping);
  EXPECT_TRUE(back->sim.drives == host::DriveTorqueSettings{}) << "the defaults, not written";
  sim.drives.rated_torque = 1.27;
  sim.drives.coulomb_friction = 0.035;
  sim.drives.viscous_friction = 2e-4;
  sim.drives.torque_noise = 1.5;
  const host::Result<host::RobotFile> drives = host::parse_robot_yaml(host::robot_to_yaml(r, &sim), "<drives>");
  ASSERT_TRUE(drives) << drives.error().message;
  EXPECT_TRUE(drives->sim.drives == sim.drives) << host::robot_to_yaml(r, &sim);
  const host::Result<host::RobotFile> no_sim = host::parse_robot_yaml(host::robot_to_yaml(r), "<no sim>");
  ASSERT_TRUE(no_sim) << no_sim.error().message;
  EXPECT_FALSE(no_sim->has_sim);
}

// Issue 37: the cables' own numbers. A robot-level `cable` section is every cable's default, a
// cable's entry overrides it; they are the model's (Robot), and the plant's EA defaults to them.
TEST(RobotFile, CableMassAndStiffnessArePartOfTheModel) {
  const Robot plain = test::load_robot("unibo-4cable");
  for (int i = 0; i < plain.n; ++i) {  // without the keys: massless and inextensible, as the paper's
    EXPECT_EQ(plain.cables[i].mass_per_length, 0.0);
    EXPECT_EQ(plain.cables[i].ea, 0.0);
  }
  EXPECT_FALSE(plain.heavy_cables());
  const std::string base = host::robot_to_yaml(plain);
  EXPECT_EQ(base.find("mass_per_length"), std::string::npos) << "massless cables write no key";
  std::string text = base + "cable: {mass_per_length: 0.05, ea: 2.0e6}\n";
  // Cable 3 (index 2) overrides both.
  const std::string third = "  - name: \"" + std::string(plain.cables[2].name) + "\"\n";
  const std::size_t at = text.find(third);
  ASSERT_NE(at, std::string::npos);
  text.insert(at + third.size(), "    mass_per_length: 0.2\n    ea: 5.0e6\n");
  const host::Result<host::RobotFile> r = host::parse_robot_yaml(text, "<cable>");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->robot.heavy_cables());
  for (int i = 0; i < r->robot.n; ++i) {
    EXPECT_EQ(r->robot.cables[i].mass_per_length, i == 2 ? 0.2 : 0.05) << i;
    EXPECT_EQ(r->robot.cables[i].ea, i == 2 ? 5.0e6 : 2.0e6) << i;
  }
  EXPECT_EQ(r->sim.ea, 5.0e6) << "the plant's one EA: the stiffest cable's";
  const host::Result<host::RobotFile> with_sim = host::parse_robot_yaml(text + "sim: {ea: 3e5}\n", "<sim>");
  ASSERT_TRUE(with_sim) << with_sim.error().message;
  EXPECT_EQ(with_sim->sim.ea, 3e5) << "sim.ea, when given, is the plant's";
  // Written and read back exactly.
  const host::Result<host::RobotFile> back = host::parse_robot_yaml(host::robot_to_yaml(r->robot), "<back>");
  ASSERT_TRUE(back) << back.error().message;
  for (int i = 0; i < r->robot.n; ++i) {
    EXPECT_EQ(back->robot.cables[i].mass_per_length, r->robot.cables[i].mass_per_length);
    EXPECT_EQ(back->robot.cables[i].ea, r->robot.cables[i].ea);
  }
  // Bad values are refused naming the key; unknown keys in the section too.
  const struct {
    const char* section;
    const char* key;
    const char* reason;
  } bad[] = {
      {"cable: {mass_per_length: -0.1}", "cables[0].mass_per_length", "within 0 .. 100 kg/m"},
      {"cable: {mass_per_length: 1e3}", "cables[0].mass_per_length", "within 0 .. 100 kg/m"},
      {"cable: {ea: -5}", "cables[0].ea", "within 0 .. 1e11 N"},
      {"cable: {ea: .nan}", "ea", ""},
      {"cable: {mass: 0.05}", "cable.mass", "unknown key"},
      {"cable: 0.05", "cable", ""},
  };
  for (const auto& b : bad) {
    const host::Result<host::RobotFile> e = host::parse_robot_yaml(base + b.section + "\n", "<bad>");
    ASSERT_FALSE(e) << b.section;
    EXPECT_NE(e.error().message.find(std::string(b.key) + ":"), std::string::npos) << e.error().message;
    EXPECT_NE(e.error().message.find(b.reason), std::string::npos) << e.error().message;
  }
}

// A long name of stray UTF-8 continuation bytes is shortened, not emptied (the fuzzer found one
// that the boundary search walked back to nothing).
TEST(RobotFile, ALongNameOfStrayBytesIsShortenedNotEmptied) {
  std::string text = host::robot_to_yaml(test::load_robot("unibo-4cable"));
  const std::string from = "name: \"2\"";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "name: \"2" + std::string(50, '\xae') + "\"");
  const host::Result<host::RobotFile> r = host::parse_robot_yaml(text, "<stray>");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GT(std::strlen(r->robot.cables[1].name), 20u);
  const host::Result<host::RobotFile> back = host::parse_robot_yaml(host::robot_to_yaml(r->robot), "<again>");
  EXPECT_TRUE(back) << back.error().message;
}

// A name with a control character (a NUL ended the record early: the fuzzer found it) is refused by key.
TEST(RobotFile, NamesWithControlCharactersAreRefused) {
  std::string text = host::robot_to_yaml(test::load_robot("unibo-4cable"));
  const std::string from = "name: \"2\"";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), std::string("name: \"2\\x00x\""));
  const host::Result<host::RobotFile> r = host::parse_robot_yaml(text, "<nul>");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cables[1].name"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("control character"), std::string::npos) << r.error().message;
}

}  // namespace cdpr

namespace cdpr {
namespace {

// The authors' calibrated-robot JSON (IRMA-LAB/cdpr_matlab's conversion, as in
// ../shared/data/unibo-experiments/robot-calibrated.json), two cables of it. Its frequencies against
// the authors' own are checked on the real file in test_experiments (AuthorsExperiments).
const char* kAuthorsRobot = R"({"name": "GRAB", "g": 9.80665, "gravity_dir": [0.6, 0, -0.8], "mass": 8.0,
  "inertia_G_local": [[0.13, 0.0, 0.0], [0.0, 0.18, 0.0], [0.0, 0.0, 0.26]], "com_local": [0.001, -0.002, 0.2],
  "rotation": "RxRyRz", "pulley_convention": {"swivel_axis": "z", "entry_sign": 1}, "_doc": {"source": "x"},
  "cables": [{"id": 1, "d": [0.2, -1.3, 0.5], "r": 0.0225, "a_local": [-0.14, -0.22, 0.26],
              "x": [0, 1, 0], "y": [0, 0, -1], "z": [-1, 0, 0]},
             {"id": 3, "d": [2.1, 0.97, 0.56], "r": 0.0226, "a_local": [0.14, 0.22, 0.27],
              "x": [0, -1, 0], "y": [0, 0, -1], "z": [1, 0, 0]}]})";

TEST(RobotFile, TheAuthorsCalibratedRobotFormatIsRead) {
  const host::Result<host::RobotFile> r = host::parse_robot_yaml(kAuthorsRobot, "<authors>");
  ASSERT_TRUE(r) << r.error().message;
  const Robot& robot = r->robot;
  EXPECT_STREQ(robot.name, "GRAB");
  ASSERT_EQ(robot.n, 2);
  EXPECT_EQ(robot.angles, AngleConvention::kXyz);
  EXPECT_EQ(robot.gravity, Vec3<double>(9.80665 * 0.6, 0.0, 9.80665 * -0.8));
  EXPECT_EQ(robot.mass, 8.0);
  EXPECT_EQ(robot.inertia_com(1, 1), 0.18);
  EXPECT_EQ(robot.com, Vec3<double>(0.001, -0.002, 0.2));
  EXPECT_STREQ(robot.cables[1].name, "3");
  EXPECT_EQ(robot.cables[1].d, Vec3<double>(2.1, 0.97, 0.56));
  EXPECT_EQ(robot.cables[1].radius, 0.0226);
  EXPECT_EQ(robot.cables[1].z, Vec3<double>(1, 0, 0));
  EXPECT_EQ(robot.cables[0].attachment, Vec3<double>(-0.14, -0.22, 0.26));
  EXPECT_FALSE(r->winch_given);
  bool said = false;
  for (const std::string& w : r->warnings) said = said || w.find("authors' calibrated-robot JSON") != std::string::npos;
  EXPECT_TRUE(said) << "the format it was read as is said";
}

TEST(RobotFile, TheAuthorsFormatRefusesWhatItCannotRead) {
  const std::string good = kAuthorsRobot;
  struct Case {
    std::string from, to, key, reason;
  };
  const Case cases[] = {
      {"\"_doc\"", "\"colour\"", "colour", "unknown key"},
      {"\"r\": 0.0226", "\"r\": 0.0226, \"radius\": 1", "cables[1].radius", "unknown key"},
      {"RxRyRz", "RyRxRz", "rotation", "RxRyRz (xyz) or RzRyRx (zyx)"},
      {"\"swivel_axis\": \"z\"", "\"swivel_axis\": \"y\"", "pulley_convention", "only {swivel_axis: z"},
      {"\"g\": 9.80665, ", "", "gravity_dir", "g (a number)"},
      {"\"mass\": 8.0,", "", "platform.mass", "missing"},
      {"\"mass\": 8.0", "\"mass\": -8.0", "", "mass"},
  };
  for (const Case& c : cases) {
    std::string text = good;
    const size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    const host::Result<host::RobotFile> r = host::parse_robot_yaml(text, "<authors>");
    ASSERT_FALSE(r) << c.from << " -> " << c.to;
    EXPECT_EQ(r.error().status, Status::kInvalidRobot);
    const std::string& m = r.error().message;
    EXPECT_NE(m.find("<authors>: " + c.key), std::string::npos) << m;
    EXPECT_NE(m.find(c.reason), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace cdpr
