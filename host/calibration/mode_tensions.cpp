#include "cdpr/host/calibration/mode_tensions.hpp"

#include <Eigen/QR>

#include "cdpr/dynamics/mass_matrix.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/statics/geometric_stiffness.hpp"

namespace cdpr::host {

Status mode_tension_shapes(const Robot& robot, const EquilibriumAnalysis& eq, Eigen::MatrixXd& shapes) {
  const int lambda = eq.modal.lambda, n = robot.n;
  shapes.setZero(n, lambda);
  PoseKinematics<double> kin;
  if (const Status st = compute_pose_kinematics(robot, eq.pose, kin); st != Status::kOk) return st;
  const Mat6<double> M = mass_matrix(robot, kin.R);
  const Mat6<double> KQ = stiffness_with_load(robot, kin, eq.tensions);
  const Eigen::MatrixXd Xi_t = kin.Xi.topRows(n).transpose();  // 6 × n: Ξᵀ
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Xi_t);
  for (int j = 0; j < lambda; ++j) {
    const Eigen::Matrix<double, 6, 1> dt =
        eq.free_motion.Xi_perp.leftCols(lambda) * eq.modal.modes.col(j).head(lambda);  // δt, eq. (23)
    const Eigen::Matrix<double, 6, 1> rhs = (eq.modal.omega_squared[j] * M - KQ) * dt;
    shapes.col(j) = qr.solve(rhs);
  }
  return Status::kOk;
}

}  // namespace cdpr::host
