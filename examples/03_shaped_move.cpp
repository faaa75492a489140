// 03: a move planned with the paper's multi-mode input shaper (Section VI) and streamed as cable-length
// setpoints, one per control period, as the winch controller sends them to the drives.
//   example_03_shaped_move [ROBOT.yaml]
#include <cstdio>

#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/motion/setpoint_generator.hpp"

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : CDPR_ROBOTS_DIR "/unibo-4cable.yaml";
  const cdpr::host::Result<cdpr::host::RobotFile> file = cdpr::host::load_robot_file(path);
  if (!file) {
    std::fprintf(stderr, "%s\n", file.error().message.c_str());
    return 2;
  }
  const cdpr::Robot& robot = file->robot;
  cdpr::MoveRequest request;
  request.from << 0.36, -0.82, -0.37, 0, 0, 0.12;  // the paper's ζs and ζe (controlled x y z e3)
  request.to << 1.82, 0.55, -0.37, 0, 0, 0.0;
  cdpr::default_controlled_split(robot.n, request.controlled);
  request.kind = cdpr::LawKind::kShaped;
  request.T = 1.5;
  request.alpha = 0.2;
  request.control_period = 2e-3;  // 500 Hz
  cdpr::Plan plan;
  cdpr::PlanReport report;
  cdpr::Status st = cdpr::plan_move(robot, request, plan, report);
  if (st != cdpr::Status::kOk) {
    std::fprintf(stderr, "plan: %s\n", cdpr::status_name(st));
    return 1;
  }
  cdpr::SetpointGenerator generator;
  cdpr::TensionPrediction prediction;
  st = generator.check_and_arm(robot, plan, &prediction);  // the dry run: refuses a plan that slackens a cable
  if (st != cdpr::Status::kOk) {
    std::fprintf(stderr, "start: %s\n", cdpr::status_name(st));
    return 1;
  }
  std::printf("shaped move of %.3f s; lowest predicted tension %.2f N\n", plan.motion.duration(),
              prediction.min_tension.minCoeff());
  cdpr::Setpoint sp;
  for (int k = 0; k < 100000; ++k) {  // bounded: the plan holds after T + ΔT
    const double t = k * plan.control_period;
    if (generator.process(t, sp) != cdpr::Status::kOk) return 1;
    if (k % 100 == 0) {
      std::printf("t %.2f s:", t);
      for (int i = 0; i < robot.n; ++i) std::printf(" l%d %.4f", i + 1, sp.lengths[i]);
      std::printf("\n");
    }
    if (sp.phase == cdpr::Phase::kHolding) break;
  }
  return 0;
}
