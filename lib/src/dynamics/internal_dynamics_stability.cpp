#include "cdpr/dynamics/internal_dynamics_stability.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "cdpr/dynamics/internal_dynamics.hpp"
#include "cdpr/solver/real_eigenvalues.hpp"

namespace cdpr {
namespace {

// Central-difference steps: ~ε^⅓ of the coordinates' scale (1 m, 1 rad), where truncation and
// rounding errors of the acceleration balance (relative error ~1e-10).
constexpr double kStep = 1e-5;
// An eigenvalue counts as real when its imaginary part is below this fraction of its size (the
// differences leave ~1e-10 of it).
constexpr double kRealFraction = 1e-6;

}  // namespace

Status zero_dynamics_at_rest(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& pose,
                             ZeroDynamics& out) {
  out = ZeroDynamics{};
  const int n = robot.n, lambda = 6 - n;
  if (controlled.n != n) return Status::kInvalidArgument;
  if (!pose.allFinite()) return Status::kNotFinite;
  PoseKinematics<double> kin;
  DynamicsOutput dyn;
  const VecN<double> held = VecN<double>::Zero(n);
  MatFF<double> A(lambda, lambda);
  for (int j = 0; j < lambda; ++j) {
    Vec6<double> plus = pose, minus = pose;
    plus[controlled.free_at(j)] += kStep;
    minus[controlled.free_at(j)] -= kStep;
    Status st = internal_dynamics(robot, controlled, ControlledMotion::kPrescribed, plus, Vec6<double>::Zero(), held,
                                  false, kin, dyn, CableOutputs::kDirections);
    if (st != Status::kOk) return st;
    const VecF<double> a_plus = dyn.free_acceleration;
    st = internal_dynamics(robot, controlled, ControlledMotion::kPrescribed, minus, Vec6<double>::Zero(), held, false,
                           kin, dyn, CableOutputs::kDirections);
    if (st != Status::kOk) return st;
    A.col(j) = (a_plus - dyn.free_acceleration) / (2.0 * kStep);
  }
  if (!A.allFinite()) return Status::kNotFinite;
  double re[kMaxFree], im[kMaxFree];
  const Status st = real_eigenvalues(A, re, im);
  if (st != Status::kOk) return st;
  // Ascending by real part (at most 4: insertion).
  for (int i = 1; i < lambda; ++i)
    for (int k = i; k > 0 && re[k] < re[k - 1]; --k) {
      const double r = re[k], m = im[k];
      re[k] = re[k - 1];
      im[k] = im[k - 1];
      re[k - 1] = r;
      im[k - 1] = m;
    }
  out.lambda = lambda;
  for (int i = 0; i < lambda; ++i) {
    out.real[i] = re[i];
    out.imaginary[i] = im[i];
    const double size = std::sqrt(re[i] * re[i] + im[i] * im[i]);
    out.fastest = std::fmax(out.fastest, std::sqrt(size));
    // Re √a for a = re + i·im (principal root): √((|a| + re)/2); 0 for a real negative a (within
    // what the differences leave of an imaginary part).
    const bool oscillates = std::fabs(im[i]) <= kRealFraction * size && re[i] <= 0.0;
    const double growth = oscillates ? 0.0 : std::sqrt(0.5 * std::fmax(0.0, size + re[i]));
    out.growth_rate = std::fmax(out.growth_rate, growth);
  }
  out.stable = out.growth_rate <= kGrowthTolerance;
  return Status::kOk;
}

}  // namespace cdpr
