// 01: inverse kinematics with swivel pulleys and the Jacobians, at one pose of the paper's robot.
//   example_01_inverse_kinematics [ROBOT.yaml]
#include <cstdio>

#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : CDPR_ROBOTS_DIR "/unibo-4cable.yaml";
  const cdpr::host::Result<cdpr::host::RobotFile> file = cdpr::host::load_robot_file(path);
  if (!file) {
    std::fprintf(stderr, "%s\n", file.error().message.c_str());
    return 2;
  }
  const cdpr::Robot& robot = file->robot;
  cdpr::Vec6<double> pose;
  pose << 1.0, -0.2, -0.3, 0.05, -0.05, 0.1;  // x y z (m), xyz Tait-Bryan angles (rad)
  cdpr::PoseKinematics<double> kin;
  const cdpr::Status st = cdpr::compute_pose_kinematics(robot, pose, kin);
  if (st != cdpr::Status::kOk) {
    std::fprintf(stderr, "inverse kinematics: %s\n", cdpr::status_name(st));
    return 1;
  }
  std::printf("%s at x %.2f y %.2f z %.2f m:\n", robot.name, pose[0], pose[1], pose[2]);
  for (int i = 0; i < robot.n; ++i) {
    std::printf("  cable %s: length %.4f m, tangency angle psi %.3f rad, dl/dzeta:", robot.cables[i].name,
                kin.lengths[i], kin.cables[i].psi);
    for (int k = 0; k < 6; ++k) std::printf(" %+.4f", kin.J(i, k));
    std::printf("\n");
  }
  return 0;
}
