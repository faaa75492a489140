// The firmware's use of the library on the target: IK, equilibrium from cable lengths and the
// natural frequencies there; then a move planned and checked (check_move: the dry run with the winch
// limits) and the control cycle itself (WinchController::process: setpoints, supervision, the CiA 402
// master), so the linked image holds the whole path. No drives answer on a bare board, so the cycle
// ends in a boot timeout: what matters here is what links. The robot is compiled in (a board has no
// file system): the paper's 4-cable prototype (paper_robot.hpp). paper_move.cpp runs the
// whole cycle against simulated drives on an emulated board (qemu_move_test.sh).
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/motion/planner.hpp"
#include "paper_robot.hpp"

// Results where a debugger (or a test harness) can read them.
volatile double g_frequencies_hz[cdpr::kMaxFree];
volatile int g_status;
volatile int g_move_status;
volatile int g_controller_state;

// Static: a board's stack is small, and these are the firmware's long-lived objects.
cdpr::control::WinchController g_controller;
cdpr::control::CheckedMove g_move;
cdpr::Plan g_plan;

int main() {
  const cdpr::Robot robot = cdpr::firmware::paper_robot();
  if (!cdpr::validate_robot(robot).ok()) return 1;
  cdpr::Vec6<double> pose;
  pose << 1.08, -0.17, -0.10, 0.0, 0.0, 0.07;
  cdpr::VecN<double> lengths;
  if (cdpr::inverse_kinematics(robot, pose, lengths) != cdpr::Status::kOk) return 2;
  cdpr::EquilibriumAnalysis analysis;
  const cdpr::Status st = cdpr::analyse_at_lengths(robot, lengths, pose, cdpr::AnalysisOptions{}, analysis);
  g_status = static_cast<int>(st);
  for (int j = 0; j < analysis.modal.lambda; ++j) g_frequencies_hz[j] = analysis.modal.frequencies_hz[j];
  if (st != cdpr::Status::kOk) return 3;

  // A move (Section VI), checked against the controller's limits, and the cycle.
  const cdpr::control::ControllerConfig config =
      cdpr::control::make_controller_config(robot, 1000.0, cdpr::bus::WinchLimits{});
  if (g_controller.init(robot, config) != cdpr::Status::kOk) return 4;
  cdpr::MoveRequest request;
  request.from << 0.36, -0.82, -0.37, -0.35, 0.51, 0.12;
  request.to << 1.82, 0.55, -0.37, 0.38, -0.25, 0.0;
  cdpr::default_controlled_split(4, request.controlled);
  cdpr::PlanReport report;
  cdpr::Status move = cdpr::plan_move(robot, request, g_plan, report);
  if (move == cdpr::Status::kOk) move = cdpr::control::check_move(robot, g_controller.limits(), g_plan, g_move);
  g_move_status = static_cast<int>(move);
  g_controller.start();
  cdpr::bus::FrameBuffer tx;
  for (std::uint64_t k = 1; k <= 3000; ++k) {
    tx.clear();
    g_controller.process(k * 1000, nullptr, 0, tx);  // a board would hand tx to its CAN controller here
    if (g_controller.state() == cdpr::control::ControllerState::kHolding) g_controller.submit(g_move);
  }
  cdpr::control::Event e;
  while (g_controller.pop_event(e)) {
  }
  g_controller_state = static_cast<int>(g_controller.state());
  return 0;
}
