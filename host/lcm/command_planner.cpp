// CommandListener's planner: its own thread plans one goal at a time, never the LCM thread and never
// the cycle (a goal is held to its bounds, planned, dry-run with the winch limits, then handed to the
// cycle through the mailbox; a stop that came during planning makes the result stale).
#include <cstdio>

#include "cdpr/host/control/event_text.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"
#include "cdpr/statics/hanging_guess.hpp"

namespace cdpr::host {

// ---- the planner's thread --------------------------------------------------------------------------

void CommandListener::plan_loop() {
  run_at_normal_priority("cdpr-planner");
  std::unique_lock<std::mutex> lock(plan_mutex_);
  for (;;) {
    plan_cv_.wait(lock, [this] { return goal_waiting_ || !running_.load(); });
    if (!running_.load()) return;
    const MoveRequest req = goal_;
    const Claim answer = goal_answer_;
    const std::uint32_t stops = goal_stops_;
    goal_waiting_ = false;
    planning_ = true;
    lock.unlock();
    plan_goal(req, stops, answer);
    lock.lock();
    planning_ = false;
  }
}

void CommandListener::plan_goal(const MoveRequest& request, std::uint32_t stops_before, const Claim& to) {
  MoveRequest req = request;
  const Snapshot now = read_snapshot();
  if (now.state != control::ControllerState::kHolding || now.pending) {
    refuse(now.utime,
           std::string("the controller is ") + control::controller_state_name(now.state) +
               (now.pending ? " with a move pending" : "") + ": a goal is taken only when holding",
           Status::kWrongState, to);
    return;
  }
  // From the equilibrium at the winches' lengths (the last streamed pose is the guess).
  VecN<double> lengths(now.n);
  for (int i = 0; i < now.n; ++i) lengths[i] = now.lengths[i];
  Vec6<double> guess;
  for (int k = 0; k < 6; ++k) guess[k] = now.pose[k];
  EquilibriumAnalysis here;
  Status st = guess.norm() > 0.0 ? analyse_at_lengths(*robot_, lengths, guess, AnalysisOptions{}, here)
                                 : Status::kNoConvergence;
  if (st != Status::kOk &&
      hanging_pose_guess(*robot_, lengths, guess) == Status::kOk)  // no pose known: from the lengths alone
    st = analyse_at_lengths(*robot_, lengths, guess, AnalysisOptions{}, here);
  if (st != Status::kOk) {
    refuse(now.utime, std::string("no equilibrium at the winches' lengths to start from: ") + status_message(st), st,
           to);
    return;
  }
  req.from = here.pose;
  if (null_move(req.from, req.to, req.controlled)) {
    refuse(now.utime, "nothing to do: the goal's controlled coordinates are where the platform is",
           Status::kInvalidArgument, to);
    return;
  }
  PlanRecord record;
  record.utime = now.utime;
  record.law = req.kind;
  record.shaper = req.shaper;
  st = plan_move(*robot_, req, record.plan, record.report);
  if (st != Status::kOk) {
    const char* where[3] = {"the start", "the goal", "a point of the path"};
    refuse(now.utime,
           std::string("no plan: ") + (record.report.failed_end >= 0 ? where[record.report.failed_end] : "the law") +
               " is not a stable equilibrium with taut cables (" + status_message(st) + ")",
           st, to);
    return;
  }
  // The dry run's cost is its period count: bounded before it runs.
  const double periods = (record.plan.motion.duration() + record.plan.hold_time) / record.plan.control_period;
  if (!(periods <= bounds::kMaxDryRunSteps)) {
    bounded_.fetch_add(1);
    char b[160];
    std::snprintf(b, sizeof b, "the dry run's period count %.0f is beyond its bound %.0f (a shorter T or shaper)",
                  periods, bounds::kMaxDryRunSteps);
    refuse(now.utime, b, Status::kOutOfRange, to);
    return;
  }
  control::CheckedMove move;
  control::check_move(*robot_, limits_, record.plan, move);
  record.check = move.report();
  record.text = move.accepted() ? "accepted" : "refused: " + refusal_text(*robot_, move.report());
  record.answer = to.to;
  telemetry_->publish_plan(record);
  if (!move.accepted()) {
    refuse(now.utime, "the move is " + record.text, move.report().status, to);
    return;
  }
  if (stops_.load(std::memory_order_acquire) != stops_before) {
    refuse(now.utime, "a stop arrived while the goal was planned: the plan is dropped", Status::kWrongState, to);
    return;
  }
  move_ = move;
  move_law_ = req.kind;
  audit_line(to, "taken: planned and checked, handed to the cycle");
  hand(to.to);  // the controller's start (or refusal) answers it
  mailbox_.store(1, std::memory_order_release);
}

}  // namespace cdpr::host
