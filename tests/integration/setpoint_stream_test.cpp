// The generator's stream against recorded references (tests/data/setpoints/*.csv): whatever makes the
// cycle or the dry run cheaper must not change what they compute. Each case plans a move, runs the
// dry run with an observer (every setpoint the cycle will stream, with the rigid and, for elastic
// cables, the elastic tensions), then streams the plan again as the cycle does (update every period
// after start) and compares both with the file (the dry run's stream; a stopped move's cycle has its
// own): poses and lengths to 1e-9 (m or rad), their rates to 1e-9 per s, tensions to 1e-6 N. Cases: Section VI's shaped
// move with elastic cables (EA 1e5 N), the same move stopped (shaped stop) at 0.8 s, the 3- and 2-cable prototypes, and
// the camera rig whose plan prescribes G (the controlled point), so the arrival and holding phases and the
// prescribed-lengths projection are all in the streams.
//
// The references were written by the code before the cycle work of issue 23, and rewritten when the
// integration became Adams–Bashforth 4 (one evaluation per step instead of Bogacki–Shampine's three):
// Section VI's stream then moved by 1.84e-9 m in the lengths and 1.9e-8 rad in the poses (the camera
// rig's by 1.0e-8 m, 7.6e-8 rad), the old integration's own error: ConvergesAtFourthOrder... below
// measures both against a converged stream, the old one 9 to 10 times farther from it.
// To rewrite them after a deliberate change of the model:
// CDPR_WRITE_SETPOINT_REFERENCE=1 build/tests/test_setpoint_stream
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cdpr/motion/planner.hpp"
#include "cdpr/motion/setpoint_generator.hpp"
#include "test_support.hpp"

namespace cdpr {
namespace {

struct Row {
  double t = 0.0;
  int phase = 0;
  std::vector<double> pose, pose_rate, lengths, rates, tensions, elastic;
};

struct Recorder : SetpointObserver {
  std::vector<Row> rows;
  Status observe(const Setpoint& s) override {
    Row r;
    r.t = s.t;
    r.phase = static_cast<int>(s.phase);
    for (int k = 0; k < 6; ++k) r.pose.push_back(s.pose[k]);
    for (int k = 0; k < 6; ++k) r.pose_rate.push_back(s.pose_rate[k]);
    for (int i = 0; i < s.lengths.size(); ++i) r.lengths.push_back(s.lengths[i]);
    for (int i = 0; i < s.length_rates.size(); ++i) r.rates.push_back(s.length_rates[i]);
    for (int i = 0; i < s.tensions.size(); ++i) r.tensions.push_back(s.tensions[i]);
    for (int i = 0; i < s.elastic_tensions.size(); ++i) r.elastic.push_back(s.elastic_tensions[i]);
    rows.push_back(r);
    return Status::kOk;
  }
};

struct Case {
  const char* name;
  const char* robot;  // targets/robots/NAME.yaml, or a path under tests/data/
  Vec6<double> from, to;
  double stop_at;  // s: a shaped stop there (< 0: none)
  double ea;       // N: elastic cables in the dry run (0: rigid)
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

Robot robot_of(const Case& c) {
  const std::string name = c.robot;
  if (name.find('/') == std::string::npos) return test::load_robot(name);
  const auto r = host::load_robot_file(test::source_path("tests/data/" + name));
  EXPECT_TRUE(r) << r.error().message;
  return r ? r->robot : Robot{};
}

std::string reference_path(const Case& c) {
  return test::source_path(std::string("tests/data/setpoints/") + c.name + ".csv");
}

void write_numbers(std::ostream& out, const std::vector<double>& v) {
  for (double x : v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, ",%.17g", x);
    out << buf;
  }
}

// One line per setpoint: t, phase, then the groups, each prefixed by its size.
void write_reference(const std::string& path, const std::vector<Row>& rows) {
  std::ofstream out(path);
  out << "# t,phase,{6 pose},{6 pose_rate},{n lengths},{n rates},{n tensions},{n or 0 elastic}: each group"
         " preceded by its size\n";
  for (const Row& r : rows) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g,%d", r.t, r.phase);
    out << buf;
    for (const auto* g : {&r.pose, &r.pose_rate, &r.lengths, &r.rates, &r.tensions, &r.elastic}) {
      out << "," << g->size();
      write_numbers(out, *g);
    }
    out << "\n";
  }
}

std::vector<Row> read_reference(const std::string& path) {
  std::vector<Row> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    auto next = [&] {
      std::getline(ss, cell, ',');
      return std::strtod(cell.c_str(), nullptr);
    };
    Row r;
    r.t = next();
    r.phase = static_cast<int>(next());
    for (auto* g : {&r.pose, &r.pose_rate, &r.lengths, &r.rates, &r.tensions, &r.elastic}) {
      const int size = static_cast<int>(next());
      for (int k = 0; k < size; ++k) g->push_back(next());
    }
    rows.push_back(r);
  }
  return rows;
}

// The largest difference of one group over the stream (and where), or +inf on a size mismatch.
struct Worst {
  double value = 0.0;
  double t = 0.0;
};
void compare(const std::vector<double>& got, const std::vector<double>& want, double t, Worst& w) {
  if (got.size() != want.size()) {
    w.value = INFINITY;
    w.t = t;
    return;
  }
  for (size_t k = 0; k < got.size(); ++k) {
    const double d = std::fabs(got[k] - want[k]);
    if (!(d <= w.value)) {
      w.value = std::isnan(d) ? INFINITY : d;
      w.t = t;
    }
  }
}

// The case's move as the planner plans it (Section VI's law, shaped, a 0.6 s hold).
Plan plan_of(const Case& c, const Robot& robot) {
  MoveRequest r;
  r.from = c.from;
  r.to = c.to;
  r.controlled = test::controlled(robot.n);
  r.kind = LawKind::kShaped;
  r.hold_time = 0.6;
  if (c.ea > 0.0) r.elasticity = CableElasticity{c.ea, 0.05};
  Plan plan;
  PlanReport report;
  EXPECT_EQ(plan_move(robot, r, plan, report), Status::kOk);
  return plan;
}

// The cycle: the plan armed and streamed as the controller does (update every period), with the stop
// where the case asks for one.
std::vector<Row> cycle_stream(const Case& c, const Robot& robot, const Plan& plan, SetpointGenerator& gen) {
  Recorder cycle;
  if (gen.arm(robot, plan) != Status::kOk) return {};
  const int periods = static_cast<int>(std::ceil((plan.motion.duration() + plan.hold_time) / plan.control_period));
  for (int k = 0; k <= periods; ++k) {
    if (c.stop_at >= 0.0 && std::fabs(k * plan.control_period - c.stop_at) < 1e-9 && gen.stop() != Status::kOk)
      return {};
    Setpoint s;
    if (gen.process(k * plan.control_period, s) != Status::kOk) return {};
    cycle.observe(s);
  }
  return cycle.rows;
}

class SetpointStream : public ::testing::TestWithParam<Case> {};

TEST_P(SetpointStream, EqualsTheRecordedReference) {
  const Case& c = GetParam();
  const Robot robot = robot_of(c);
  const Plan plan = plan_of(c, robot);

  // The dry run, every setpoint it streams (a stop is the cycle's: the dry run has none).
  Recorder dry;
  auto gen = std::make_unique<SetpointGenerator>();
  TensionPrediction p;
  ASSERT_EQ(gen->check_and_arm(robot, plan, &p, &dry), Status::kOk);
  Recorder cycle;
  cycle.rows = cycle_stream(c, robot, plan, *gen);
  ASSERT_FALSE(cycle.rows.empty());

  // One file per case, the dry run's stream; a stopped move's cycle differs from it and has its own.
  const std::string path = reference_path(c);
  const std::string cycle_path = path.substr(0, path.size() - 4) + "-cycle.csv";
  const bool stopped = c.stop_at >= 0.0;
  if (std::getenv("CDPR_WRITE_SETPOINT_REFERENCE")) {
    write_reference(path, dry.rows);
    if (stopped) write_reference(cycle_path, cycle.rows);
    GTEST_SKIP() << "references written: " << path;
  }
  struct Check {
    const std::vector<Row>* got;
    std::string file;
    bool tensions;  // the cycle streams no tensions (plan.stream_tensions is off)
  };
  for (const Check& check : {Check{&dry.rows, path, true}, Check{&cycle.rows, stopped ? cycle_path : path, false}}) {
    const std::vector<Row> want = read_reference(check.file);
    ASSERT_EQ(check.got->size(), want.size()) << check.file;
    ASSERT_GT(want.size(), 1000u) << check.file;
    Worst time, phase, pose, pose_rate, lengths, rates, tensions, elastic;
    for (size_t k = 0; k < want.size(); ++k) {
      const Row& g = (*check.got)[k];
      const Row& w = want[k];
      compare({g.t}, {w.t}, w.t, time);
      compare({static_cast<double>(g.phase)}, {static_cast<double>(w.phase)}, w.t, phase);
      compare(g.pose, w.pose, w.t, pose);
      compare(g.pose_rate, w.pose_rate, w.t, pose_rate);
      compare(g.lengths, w.lengths, w.t, lengths);
      compare(g.rates, w.rates, w.t, rates);
      if (check.tensions) {
        compare(g.tensions, w.tensions, w.t, tensions);
        compare(g.elastic, w.elastic, w.t, elastic);
      }
    }
    std::printf(
        "%s (%s): %zu setpoints; largest difference: pose %.2e, pose rate %.2e, lengths %.2e, rates %.2e, "
        "tensions %.2e, elastic %.2e\n",
        check.file.c_str(), check.tensions ? "dry run" : "cycle", want.size(), pose.value, pose_rate.value,
        lengths.value, rates.value, tensions.value, elastic.value);
    EXPECT_LE(time.value, 1e-12) << check.file << " at t = " << time.t;
    EXPECT_EQ(phase.value, 0.0) << check.file << " at t = " << phase.t;
    EXPECT_LE(pose.value, 1e-9) << check.file << " at t = " << pose.t;
    EXPECT_LE(pose_rate.value, 1e-9) << check.file << " at t = " << pose_rate.t;
    EXPECT_LE(lengths.value, 1e-9) << check.file << " at t = " << lengths.t;
    EXPECT_LE(rates.value, 1e-9) << check.file << " at t = " << rates.t;
    EXPECT_LE(tensions.value, 1e-6) << check.file << " at t = " << tensions.t;
    // The elastic tensions were recorded with the axial modes decomposed by Eigen's solver every period
    // and libm's sincos and exp; the filter now carries both from period to period (to 8.6e-10 N).
    EXPECT_LE(elastic.value, 1e-8) << check.file << " at t = " << elastic.t;
  }
}

// The integration's own error: the stream at the planned step against the same plan integrated with
// steps 2 and 16 times shorter (where both integrators agree to 1e-12). The setpoints (the lengths
// the drives are sent) are within 1e-9 m of that converged stream on the prototypes' moves and within
// 3e-9 m on the camera rig's (its controlled point's zero dynamics are 2.5 times faster); the poses
// within 2e-8 rad. And the error falls as the fourth power of the step, the order of the
// Adams-Bashforth steps that make up the stream (error ratio 16 from h to h/2; between 11 and 22 allows
// for the third-order start-up steps after each corner and the reference's own error).
TEST_P(SetpointStream, ConvergesAtFourthOrderToTheFinelyIntegratedStream) {
  const Case& c = GetParam();
  const Robot robot = robot_of(c);
  const Plan plan = plan_of(c, robot);
  auto gen = std::make_unique<SetpointGenerator>();
  std::vector<Row> streams[3];
  const int factors[3] = {1, 2, 16};
  for (int k = 0; k < 3; ++k) {
    Plan finer = plan;
    finer.substeps = plan.substeps * factors[k];
    streams[k] = cycle_stream(c, robot, finer, *gen);
    ASSERT_GT(streams[k].size(), 1000u) << factors[k];
  }
  ASSERT_EQ(streams[0].size(), streams[2].size());
  ASSERT_EQ(streams[1].size(), streams[2].size());
  Worst pose[2], lengths[2];
  for (int k = 0; k < 2; ++k) {
    for (size_t q = 0; q < streams[2].size(); ++q) {
      compare(streams[k][q].pose, streams[2][q].pose, streams[2][q].t, pose[k]);
      compare(streams[k][q].lengths, streams[2][q].lengths, streams[2][q].t, lengths[k]);
    }
  }
  std::printf("%s: against 16 steps per step: lengths %.2e m (at h/2 %.2e), poses %.2e (at h/2 %.2e)\n", c.name,
              lengths[0].value, lengths[1].value, pose[0].value, pose[1].value);
  const bool prototype = std::string(c.robot).find('/') == std::string::npos;
  EXPECT_LE(lengths[0].value, prototype ? 1e-9 : 3e-9) << "at t = " << lengths[0].t;
  EXPECT_LE(pose[0].value, 2e-8) << "at t = " << pose[0].t;
  const double order_ratio = lengths[0].value / lengths[1].value;
  EXPECT_GT(order_ratio, 11.0);
  EXPECT_LT(order_ratio, 22.0);
}

INSTANTIATE_TEST_SUITE_P(
    Moves, SetpointStream,
    ::testing::Values(Case{"section6-elastic", "unibo-4cable", test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12),
                           test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0), -1.0, 1e5},
                      Case{"section6-stopped", "unibo-4cable", test::pose(0.36, -0.82, -0.37, -0.35, 0.51, 0.12),
                           test::pose(1.82, 0.55, -0.37, 0.38, -0.25, 0.0), 0.8, 0.0},
                      Case{"unibo-3cable", "unibo-3cable", test::pose(1.07, -0.85, -0.40, 0, 0, 0),
                           test::pose(1.22, -0.70, -0.32, 0, 0, 0), -1.0, 0.0},
                      Case{"unibo-2cable", "unibo-2cable", test::pose(0.83, -0.54, -0.67, 0, 0, 0),
                           test::pose(1.03, -0.54, -0.55, 0, 0, 0), -1.0, 0.0},
                      Case{"camrig-g", "user_robots/user-4cable-camrig.yaml", test::pose(1.2, 1.0, 1.5, 0, 0, 0),
                           test::pose(2.8, 2.0, 1.2, 0, 0, 0), -1.0, 0.0}),
    [](const auto& info) {
      std::string s = info.param.name;
      for (char& ch : s)
        if (ch == '-') ch = '_';
      return s;
    });

}  // namespace
}  // namespace cdpr
