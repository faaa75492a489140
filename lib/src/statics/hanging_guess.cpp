#include "cdpr/statics/hanging_guess.hpp"

#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/solver/dense_solve.hpp"

namespace cdpr {
namespace {
constexpr int kScanSteps = 64;
constexpr int kRefineIterations = 20;
constexpr double kMaxStep = 0.2;  // m per Gauss-Newton step
}  // namespace

Status hanging_pose_guess(const Robot& robot, const VecN<double>& lengths, Vec6<double>& guess) {
  if (lengths.size() != robot.n) return Status::kInvalidArgument;
  if (!lengths.allFinite()) return Status::kNotFinite;
  Vec3<double> centroid = Vec3<double>::Zero();
  double top = robot.cables[0].d.z();
  for (int i = 0; i < robot.n; ++i) {
    centroid += robot.cables[i].d / robot.n;
    top = robot.cables[i].d.z() < top ? robot.cables[i].d.z() : top;
  }
  const double depth = 2.0 * lengths.maxCoeff();
  PoseKinematics<double> kin;
  Vec6<double> best = Vec6<double>::Zero();
  double best_error = -1.0;
  for (int k = 1; k <= kScanSteps; ++k) {
    Vec6<double> pose = Vec6<double>::Zero();
    pose.head<2>() = centroid.head<2>();
    pose[2] = top - depth * k / kScanSteps;
    if (compute_pose_kinematics(robot, pose, kin) != Status::kOk) continue;
    const double e = (kin.lengths - lengths).norm();
    if (best_error < 0.0 || e < best_error) {
      best_error = e;
      best = pose;
    }
  }
  if (best_error < 0.0) return Status::kAttachmentInsidePulley;
  for (int it = 0; it < kRefineIterations; ++it) {
    if (compute_pose_kinematics(robot, best, kin) != Status::kOk) break;
    const VecN<double> r = kin.lengths - lengths;
    const Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxCables, 3> Jp = kin.J.leftCols<3>();
    Vec3<double> step;
    if (robot.n <= 3) {  // minimum-norm step −Jpᵀ (Jp Jpᵀ)⁻¹ r
      const MatNN<double> gram = Jp * Jp.transpose();
      const Eigen::FullPivLU<MatNN<double>> lu = rank_revealing_lu(gram);
      if (!lu.isInvertible()) break;
      const VecN<double> y = lu.solve(r);
      step = -Jp.transpose() * y;
    } else {  // least-squares step −(Jpᵀ Jp)⁻¹ Jpᵀ r
      const Mat3<double> gram = Jp.transpose() * Jp;
      const Eigen::FullPivLU<Mat3<double>> lu = rank_revealing_lu(gram);
      if (!lu.isInvertible()) break;
      const Vec3<double> rhs = Jp.transpose() * r;
      step = -lu.solve(rhs);
    }
    if (step.norm() > kMaxStep) step *= kMaxStep / step.norm();
    Vec6<double> next = best;
    next.head<3>() += step;
    if (next[2] > top) next[2] = top - 0.01;  // stay below the pulleys
    best = next;
    if (step.norm() < 1e-9) break;
  }
  guess = best;
  return Status::kOk;
}

}  // namespace cdpr
