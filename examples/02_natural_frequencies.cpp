// 02: the equilibrium the platform reaches from cable lengths, and its natural frequencies there
// (the paper's Section V-A procedure: direct geometrico-static problem, M⊥, K⊥, eigenproblem).
//   example_02_natural_frequencies [ROBOT.yaml l1 .. ln]
#include <cstdio>
#include <cstdlib>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/statics/hanging_guess.hpp"

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : CDPR_ROBOTS_DIR "/unibo-4cable.yaml";
  const cdpr::host::Result<cdpr::host::RobotFile> file = cdpr::host::load_robot_file(path);
  if (!file) {
    std::fprintf(stderr, "%s\n", file.error().message.c_str());
    return 2;
  }
  const cdpr::Robot& robot = file->robot;
  cdpr::VecN<double> lengths(robot.n);
  const double example[4] = {1.2621, 1.3942, 1.4089, 1.2554};  // the prototype's experiment 1
  for (int i = 0; i < robot.n; ++i) lengths[i] = argc > 2 + i ? std::atof(argv[2 + i]) : example[i % 4];
  cdpr::Vec6<double> guess;
  if (cdpr::hanging_pose_guess(robot, lengths, guess) != cdpr::Status::kOk) return 1;
  cdpr::EquilibriumAnalysis a;
  const cdpr::Status st = cdpr::analyse_at_lengths(robot, lengths, guess, cdpr::AnalysisOptions{}, a);
  if (st != cdpr::Status::kOk) {
    std::fprintf(stderr, "equilibrium: %s\n", cdpr::status_name(st));
    return 1;
  }
  std::printf("equilibrium pose:");
  for (int k = 0; k < 6; ++k) std::printf(" %.4f", a.pose[k]);
  std::printf("\ntensions (N):");
  for (int i = 0; i < robot.n; ++i) std::printf(" %.2f", a.tensions[i]);
  std::printf("\n%s; natural frequencies (Hz):", a.modal.stable ? "stable" : "unstable");
  for (int j = 0; j < a.modal.lambda; ++j) std::printf(" %.4f", a.modal.frequencies_hz[j]);
  std::printf("\n");
  return a.modal.stable ? 0 : 1;
}
