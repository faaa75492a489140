// The firmware's use of the library on the target: IK, equilibrium from cable lengths and the
// natural frequencies there; then a move planned and checked (check_move: the dry run with the winch
// limits) and the control cycle itself (WinchController::process: setpoints, supervision, the CiA 402
// master), so the linked image holds the whole path. No drives answer on a bare board, so the cycle
// ends in a boot timeout: what matters here is what links. The robot is compiled in (a board has no
// file system): the paper's 4-cable prototype, Tables 1-2 (as targets/robots/unibo-4cable.yaml).
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/motion/planner.hpp"

namespace {

cdpr::Robot paper_robot() {
  using V = cdpr::Vec3<double>;
  cdpr::Robot r;
  r.n = 4;
  r.mass = 8.0;
  r.inertia_com << 0.1338, 0.0059, 0.0021, 0.0059, 0.1814, -0.0055, 0.0021, -0.0055, 0.2602;
  r.com = V(0.002, -0.002, 0.200);
  const V d[4] = {V(0.219, -1.316, 0.527), V(2.295, -1.158, 0.521), V(2.153, 0.973, 0.560), V(0.0532, 0.796, 0.532)};
  const V a[4] = {V(-0.144, -0.219, 0.264), V(0.115, -0.233, 0.270), V(0.142, 0.220, 0.266), V(-0.120, 0.236, 0.266)};
  const V x[4] = {V(0, 1, 0), V(-1, 0, 0), V(0, -1, 0), V(1, 0, 0)};
  for (int i = 0; i < 4; ++i) {
    r.cables[i].d = d[i];
    r.cables[i].attachment = a[i];
    r.cables[i].x = x[i];
    r.cables[i].y = V(0, 0, -1);
    r.cables[i].z = x[i].cross(r.cables[i].y);
    r.cables[i].radius = 0.025;
    r.cables[i].winch.node_id = i + 1;
  }
  return r;
}

}  // namespace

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
  const cdpr::Robot robot = paper_robot();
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
