// The direct geometrico-static problem with heavy cables (issue 37): from the unstretched lengths the
// winches paid out, the pose where the platform rests, each cable an elastic catenary from its
// pulley's exit point (statics/catenary_cable.hpp). Six equations, the platform's balance
//   Σ_i [F_i; a′_i × F_i] + f = 0   (F_i the catenary's force on the platform at A_i, f eq. 25),
// in the six pose coordinates: the cables' tensions are no unknowns (each cable's catenary gives its
// own from its span and length). The Jacobian: dA_i = dp − ã′_i ω with F_i's rate ∂F_i/∂A_i (the
// cable's through its pulley, heavy_cable_rate()), d(a′_i × F_i) = ã′_i dF_i + F̃_i ã′_i ω, and the
// load's −Q D (eq. 39). With massless rigid cables this is eq. (36)-(39)'s K + Q.
// Residuals are scaled by the applied force W = ‖m g + φ‖ as in statics/equilibrium.hpp.
#pragma once

#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/model/skew.hpp"
#include "cdpr/solver/bounded_newton.hpp"
#include "cdpr/statics/catenary_cable.hpp"
#include "cdpr/statics/equilibrium.hpp"
#include "cdpr/statics/external_wrench.hpp"

namespace cdpr {

template <class S>
struct CatenaryEquilibrium {
  Vec6<S> pose;
  VecN<S> tensions;         // at the platform, T_A
  VecN<S> tensions_pulley;  // at the pulley's exit point, T_B
  VecN<S> tensions_lowest;  // the smallest along each span
  HeavyCable<S> cables[kMaxCables];
  NewtonReport report;
};

namespace detail {

template <class S>
struct CatenaryLengthsProblem {
  using Vector = Vec6<S>;
  using Matrix = Mat6<S>;
  const RobotT<S>& robot;
  const VecN<S>& lengths;
  S W;
  HeavyCable<S> cables[kMaxCables];
  int size() const { return 6; }
  Status evaluate(const Vector& zeta, Vector& r, Matrix& J) {
    const AngleTrig<S> trig = angle_trig(Vec3<S>(zeta.template tail<3>()));
    const Mat3<S> R = rotation_matrix(robot.angles, trig);
    const Mat3<S> H = angular_velocity_map(robot.angles, trig);
    const Vec3<S> p = zeta.template head<3>();
    Vec6<S> wrench = external_wrench(robot, R);
    Mat6<S> K = Mat6<S>::Zero();  // ∂(cables' wrench)/∂[p; ω]
    K.template bottomRightCorner<3, 3>() -= load_stiffness_block(robot, R);
    for (int i = 0; i < robot.n; ++i) {
      const Vec3<S> a_prime = R * robot.cables[i].attachment;
      const Status st =
          heavy_cable(robot.cables[i], Vec3<S>(p + a_prime), a_prime, lengths[i], robot.gravity, cables[i]);
      if (st != Status::kOk) return st;
      const CatenarySolution<S>& c = cables[i].catenary;
      wrench.template head<3>() += c.force_end;
      wrench.template tail<3>() += a_prime.cross(c.force_end);
      const Mat3<S> a = skew(a_prime);
      const Mat3<S>& Ki = cables[i].force_end_rate;  // the exit point following
      K.template topLeftCorner<3, 3>() += Ki;
      K.template topRightCorner<3, 3>() -= Ki * a;
      K.template bottomLeftCorner<3, 3>() += a * Ki;
      K.template bottomRightCorner<3, 3>() += -a * Ki * a + skew(c.force_end) * a;
    }
    r = wrench / W;
    J = K * twist_map(H) / W;
    return Status::kOk;
  }
  void limit_step(const Vector&, Vector& dx) const {
    static constexpr int kAngles[3] = {3, 4, 5};
    using std::abs;
    S largest(0);
    for (int k : kAngles) largest = abs(dx[k]) > largest ? abs(dx[k]) : largest;
    if (largest > S(kMaxAngleStep)) dx *= S(kMaxAngleStep) / largest;
  }
};

}  // namespace detail

// Equilibrium from the unstretched paid-out lengths, starting at `guess` (the massless
// equilibrium_from_lengths() of the same lengths is a good one: 0.15 m off on the stadium).
// Statuses: kInvalidArgument (sizes, lengths ≤ 0, no weight per length and no EA on some cable: use
// the massless model), kNotFinite, the cables' statuses, kNoConvergence.
template <class S>
Status catenary_equilibrium_from_lengths(const RobotT<S>& robot, const VecN<S>& lengths, const Vec6<S>& guess,
                                         const NewtonOptions& options, CatenaryEquilibrium<S>& out) {
  if (lengths.size() != robot.n) return Status::kInvalidArgument;
  if (!all_finite(lengths) || !all_finite(guess)) return Status::kNotFinite;
  for (int i = 0; i < robot.n; ++i) {
    if (!(lengths[i] > S(0))) return Status::kInvalidArgument;
    if (!(robot.cables[i].mass_per_length > S(0)) && !(robot.cables[i].ea > S(0))) return Status::kInvalidArgument;
  }
  detail::CatenaryLengthsProblem<S> problem{robot, lengths, detail::force_scale(robot), {}};
  Vec6<S> x = guess;
  NewtonReport report;
  const Status st = bounded_newton<S>(problem, x, options, report);
  out.report = report;
  if (st != Status::kOk) return st;
  out.pose = x;
  out.tensions.resize(robot.n);
  out.tensions_pulley.resize(robot.n);
  out.tensions_lowest.resize(robot.n);
  for (int i = 0; i < robot.n; ++i) {
    out.cables[i] = problem.cables[i];
    out.tensions[i] = problem.cables[i].catenary.tension_end;
    out.tensions_pulley[i] = problem.cables[i].catenary.tension_start;
    out.tensions_lowest[i] = problem.cables[i].catenary.tension_lowest;
  }
  return Status::kOk;
}

}  // namespace cdpr
