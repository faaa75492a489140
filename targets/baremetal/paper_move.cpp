// The paper's Section VI move on the board, the whole cycle, from NMT start to arrival: the STD_T-IS
// move from ζs to ζe planned and checked (check_move: the dry run with the winch limits), IK,
// equilibrium and natural frequencies at ζs, then WinchController::process every 1 ms period against
// four simulated CiA 402 drives in the same image (host/sim's VirtualDrive: fixed-size, heap-free, the
// same drive the host simulation runs) on a loopback bus: bring-up (NMT, SDO configuration, enable),
// holding, the move, arrival, holding. Its report (trace.hpp) has every frame on the bus and the
// commanded lengths of every period; the same source compiled for the host prints the same
// (qemu_move_test.sh compares them). On the chip it also measures the instructions of every
// process() call, the painted stack's high-water mark and static RAM (board.hpp).
// Report lines: "Q name bits" a quantity; "M k id len data" a frame the master sent in period k, "D ..."
// one a drive sent; "L k bits..." the commanded lengths; "E k code status cable detail detail2" an
// event; "# ..." for people (not compared).
#include <optional>

#include "board.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/exit_code.hpp"
#include "cdpr/host/sim/virtual_drive.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/motion/planner.hpp"
#include "paper_robot.hpp"
#include "trace.hpp"

namespace cdpr::firmware {
namespace {

using control::ControllerState;

constexpr double kRateHz = 1000.0;
constexpr long kHoldPeriods = 200;   // held before the move and after arrival (the holding cost)
constexpr long kMaxPeriods = 20000;  // bring-up, holds and the move end well within 20 s
constexpr double kDriveSpeed = 3.0;  // m/s of cable: the simulated drives' own limit (as host/sim's)
// The winch limits the main job runs this move with (tools/scripts/run-main.sh: --max-cable-speed 2,
// the default 10 m/s²): STD_T-IS peaks near 1.6 m/s of cable.
constexpr bus::WinchLimits kLimits{2.0, 10.0};

// The CAN bus between the master (node 0 here) and the drives: every frame reaches every other
// node, to be taken at its next process() (host/can's loopback bus does the same).
class BoardBus {
 public:
  void attach(int nodes) { nodes_ = nodes; }
  void send(int from, const bus::CanFrame& f) {
    for (int k = 0; k < nodes_; ++k)
      if (k != from && !queue_[k].push(f)) ++dropped_;
  }
  bus::FrameBuffer& queue(int node) { return queue_[node]; }
  int dropped() const { return dropped_; }

 private:
  bus::FrameBuffer queue_[1 + kMaxCables];
  int nodes_ = 0;
  int dropped_ = 0;
};

struct Cost {
  std::uint64_t sum = 0;
  std::uint32_t max = 0, count = 0;
  long max_period = -1;
  void add(std::uint32_t v, long k) {
    sum += v;
    ++count;
    if (v > max) {
      max = v;
      max_period = k;
    }
  }
};

// The firmware's long-lived objects are static: a board's stack is small.
Trace g_trace;
control::WinchController g_controller;
control::CheckedMove g_move;
Plan g_plan;
std::optional<host::VirtualDrive> g_drives[kMaxCables];
BoardBus g_bus;
Cost g_moving, g_holding;

void quantity(const char* name, double v) {
  g_trace.text("Q ").text(name).sp().bits(v).line();
}

void frame(char who, long k, const bus::CanFrame& f) {
  g_trace.ch(who).sp().i(k).sp().hex(f.can_id, 3).sp().u(f.len).sp();
  for (int b = 0; b < f.len; ++b) g_trace.hex(f.data[b], 2);
  g_trace.line();
}

// Section VI: p and ε3 controlled, STD_T-IS (T = 1.5 s, α = 0.2, the multi-mode shaper over the
// path's band), checked against the controller's limits.
Status plan_paper_move(const Robot& robot) {
  MoveRequest request;
  request.from << 0.36, -0.82, -0.37, -0.35, 0.51, 0.12;
  request.to << 1.82, 0.55, -0.37, 0.38, -0.25, 0.0;
  default_controlled_split(robot.n, request.controlled);
  request.kind = LawKind::kShaped;
  request.control_period = g_controller.period();
  PlanReport report;
  Status st = plan_move(robot, request, g_plan, report);
  if (st == Status::kOk) st = control::check_move(robot, g_controller.limits(), g_plan, g_move);
  for (int i = 0; i < 6; ++i) quantity("start", g_plan.start[i]);
  for (int i = 0; i < 6; ++i) quantity("goal", g_plan.goal[i]);
  quantity("f_min", report.f_min);
  quantity("f_max", report.f_max);
  quantity("duration", g_plan.motion.duration());
  g_trace.text("# plan ").text(law_kind_title(request.kind)).text(": ").text(status_name(st)).text(", f ");
  g_trace.fixed(report.f_min, 3).text("-").fixed(report.f_max, 3).text(" Hz, ").fixed(g_plan.motion.duration(), 3);
  g_trace.text(" s").line();
  return st;
}

// IK, the equilibrium from those lengths and the natural frequencies there, at ζs.
Status analyse_start(const Robot& robot, VecN<double>& lengths) {
  if (const Status st = inverse_kinematics(robot, g_plan.start, lengths); st != Status::kOk) return st;
  EquilibriumAnalysis analysis;
  const Status st = analyse_at_lengths(robot, lengths, g_plan.start, AnalysisOptions{}, analysis);
  for (int i = 0; i < robot.n; ++i) quantity("length", lengths[i]);
  for (int j = 0; j < analysis.modal.lambda; ++j) quantity("frequency", analysis.modal.frequencies_hz[j]);
  g_trace.text("# at start: ").text(status_name(st)).text(", frequencies");
  for (int j = 0; j < analysis.modal.lambda; ++j) g_trace.sp().fixed(analysis.modal.frequencies_hz[j], 4);
  g_trace.text(" Hz").line();
  return st;
}

// One drive per cable at the counts of the start lengths, as host/sim's DriveSimulator makes them.
Status make_drives(const Robot& robot, const VecN<double>& lengths) {
  for (int i = 0; i < robot.n; ++i) {
    const bus::WinchMap map{robot.cables[i].winch, {}};
    host::VirtualDriveConfig dc;
    dc.node = static_cast<std::uint8_t>(robot.cables[i].winch.node_id);
    if (const Status st = map.to_counts(lengths[i], dc.initial_counts); st != Status::kOk) return st;
    const double cpm = map.counts_per_metre();
    dc.max_counts_per_s = kDriveSpeed * (cpm < 0 ? -cpm : cpm);
    g_drives[i].emplace(dc);
  }
  g_bus.attach(1 + robot.n);
  return Status::kOk;
}

// One period: the master's step (measured), then every drive's, in turn, on what reached it.
void period(long k, std::uint64_t now, int n) {
  bus::FrameBuffer& rx = g_bus.queue(0);
  bus::FrameBuffer tx;
  const ControllerState before = g_controller.state();
  const std::uint32_t i0 = board_instructions();
  g_controller.process(now, rx.frames, rx.count, tx);
  const std::uint32_t used = board_instructions() - i0;
  if (before == ControllerState::kMoving) g_moving.add(used, k);
  if (before == ControllerState::kHolding) g_holding.add(used, k);
  rx.clear();
  for (int f = 0; f < tx.count; ++f) {
    frame('M', k, tx.frames[f]);
    g_bus.send(0, tx.frames[f]);
  }
  for (int i = 0; i < n; ++i) {
    bus::FrameBuffer& in = g_bus.queue(1 + i);
    bus::FrameBuffer out;
    g_drives[i]->process(now, in.frames, in.count, out);
    in.clear();
    for (int f = 0; f < out.count; ++f) {
      frame('D', k, out.frames[f]);
      g_bus.send(1 + i, out.frames[f]);
    }
  }
  g_trace.text("L ").i(k);
  for (int i = 0; i < n; ++i) g_trace.sp().bits(g_controller.commanded_lengths()[i]);
  g_trace.line();
  control::Event e;
  while (g_controller.pop_event(e)) {
    g_trace.text("E ").i(k).sp().u(static_cast<unsigned>(e.code)).sp().u(static_cast<unsigned>(e.status));
    g_trace.sp().i(e.cable).sp().u(e.detail).sp().u(e.detail2).line();
  }
}

// From NMT start to arrival: bring-up, kHoldPeriods holding, the move, kHoldPeriods holding.
// The number of periods run, or -1 when the controller never got there.
long run_cycle(int n) {
  const std::uint64_t period_us = control::control_period_us(kRateHz);
  long held = 0, k = 0;
  bool submitted = false;
  board_paint_stack();  // the cycle's own high-water mark, apart from planning's
  for (; k < kMaxPeriods; ++k) {
    period(k, static_cast<std::uint64_t>(k + 1) * period_us, n);
    const ControllerState s = g_controller.state();
    if (s == ControllerState::kFault) return -1;
    if (s != ControllerState::kHolding || g_controller.move_pending()) continue;
    ++held;
    if (!submitted && held == kHoldPeriods) {
      if (g_controller.submit(g_move) != Status::kOk) return -1;
      submitted = true;
      held = 0;
    } else if (submitted && g_controller.moves_completed() == 1 && held == kHoldPeriods) {
      return k + 1;
    }
  }
  return -1;
}

void report_cost(const char* name, const Cost& c) {
  g_trace.text("# cost ").text(name).text(": periods ").u(c.count).text(", instructions per period max ").u(c.max);
  g_trace.text(" (period ").i(c.max_period).text(") mean ").u(c.count == 0 ? 0 : c.sum / c.count).line();
}

int run() {
  board_init();
  const Robot robot = paper_robot();
  g_trace.text("# the paper's Section VI move, STD_T-IS, on ").text(board_measures() ? "the chip" : "the host").line();
  Status st = g_controller.init(robot, control::make_controller_config(robot, kRateHz, kLimits));
  if (st == Status::kOk) st = plan_paper_move(robot);
  VecN<double> lengths;
  if (st == Status::kOk) st = analyse_start(robot, lengths);
  if (st == Status::kOk) st = make_drives(robot, lengths);
  const std::uint32_t planning_stack = board_stack_high_water();
  if (st == Status::kOk) st = g_controller.start();
  const long periods = st == Status::kOk ? run_cycle(robot.n) : -1;
  g_trace.text("# periods ").i(periods).text(", state ").text(control::controller_state_name(g_controller.state()));
  g_trace.text(", moves completed ").u(g_controller.moves_completed()).text(", bus frames dropped ").i(g_bus.dropped());
  g_trace.line();
  if (board_measures()) {
    report_cost("moving", g_moving);
    report_cost("holding", g_holding);
    g_trace.text("# stack: planning ").u(planning_stack).text(" B, cycle ").u(board_stack_high_water());
    g_trace.text(" B of ").u(board_stack_size()).text(" B; static RAM ").u(board_static_ram()).text(" B").line();
  }
  const bool done = st == Status::kOk && periods > 0 && g_bus.dropped() == 0;
  if (done)
    g_trace.text("# arrived").line();
  else
    g_trace.text("# FAILED: ").text(status_name(st)).line();
  g_trace.flush();
  return done ? 0 : host::exit_status(st == Status::kOk ? Status::kFault : st);
}

}  // namespace
}  // namespace cdpr::firmware

int main() {
  return cdpr::firmware::run();
}
