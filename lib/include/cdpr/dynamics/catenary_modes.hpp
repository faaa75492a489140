// The platform's small oscillations on heavy cables at fixed paid-out lengths (issue 37): all six of
// the platform's coordinates move, each cable a quasi-static elastic catenary (its own modes are far
// above or reported apart: dynamics/string_modes.hpp), so
//   K x = ω² M x,  x = [δp; δθ]
// with K = −∂(Σ_i [F_i; a′_i × F_i] + f)/∂[p; θ] (statics/catenary_equilibrium.hpp's Jacobian, whose
// cable part is each catenary's stiffness ∂F_i/∂A_i, 50× softer than EA/l on the stadium) and the rigid
// platform's mass matrix about P, M = [m I, −m s̃; m s̃, I_G + m s̃ᵀ s̃] (s = R ᴾs′, I_G = R ᴾI_G Rᵀ).
// With rigid, massless cables the λ lowest of these six tend to the paper's modes (eq. 52-55) and
// the other 6 − λ, the cables' stretch, grow without bound.
#pragma once

#include <cmath>

#include <Eigen/Eigenvalues>

#include "cdpr/model/skew.hpp"
#include "cdpr/statics/catenary_equilibrium.hpp"

namespace cdpr {

struct CatenaryModes {
  Vec6<double> omega_squared = Vec6<double>::Zero();   // ascending
  Vec6<double> frequencies_hz = Vec6<double>::Zero();  // 0 for a mode that is not oscillatory
  Mat6<double> modes = Mat6<double>::Zero();           // columns x, xᵀ M x = 1
  Mat6<double> stiffness = Mat6<double>::Zero();       // K (symmetrised), [p; θ]
  bool stable = false;
};

// At a pose of catenary_equilibrium_from_lengths() (and the same lengths). kSingular where the angles'
// map H(ε) is singular or M is not positive definite, kEigenFailure when Eigen's solver fails, and
// the cables' statuses.
inline Status catenary_modes(const Robot& robot, const VecN<double>& lengths, const Vec6<double>& pose,
                             CatenaryModes& out) {
  const double W = detail::force_scale(robot);
  detail::CatenaryLengthsProblem<double> problem{robot, lengths, W, {}};
  Vec6<double> r;
  Mat6<double> J;  // ∂r/∂ζ = (∂wrench/∂[p; ω]) D / W
  const Status st = problem.evaluate(pose, r, J);
  if (st != Status::kOk) return st;
  const AngleTrig<double> trig = angle_trig(Vec3<double>(pose.tail<3>()));
  const Mat3<double> R = rotation_matrix(robot.angles, trig);
  const Mat3<double> H = angular_velocity_map(robot.angles, trig);
  const Eigen::FullPivLU<Mat3<double>> h(H);
  if (!h.isInvertible()) return Status::kSingular;
  Mat6<double> D_inv = Mat6<double>::Identity();
  D_inv.bottomRightCorner<3, 3>() = h.inverse();
  const Mat6<double> K = -W * J * D_inv;
  out.stiffness = 0.5 * (K + K.transpose());
  const Vec3<double> s = R * robot.com;
  const Mat3<double> S = skew(s);
  Mat6<double> M;
  M << robot.mass * Mat3<double>::Identity(), -robot.mass * S, robot.mass * S,
      R * robot.inertia_com * R.transpose() + robot.mass * S.transpose() * S;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Mat6<double>> eig(out.stiffness, M);
  if (eig.info() != Eigen::Success) return Status::kEigenFailure;
  out.omega_squared = eig.eigenvalues();
  out.modes = eig.eigenvectors();
  out.stable = out.omega_squared.minCoeff() > 0.0;
  for (int k = 0; k < 6; ++k)
    out.frequencies_hz[k] = out.omega_squared[k] > 0.0 ? std::sqrt(out.omega_squared[k]) / (2.0 * kPi) : 0.0;
  return Status::kOk;
}

}  // namespace cdpr
