// Cable-length setpoints every control cycle (Section VI, eq. 61 and 65-68):
//   shaped law u_IS(t) → controlled coordinates ζ_d(t) = ζ_d,s + (ζ_d,e − ζ_d,s) u_IS(t)
//   → free coordinates ζ_f(t) by fixed-step RK4 of the internal dynamics from rest at equilibrium
//   → cable lengths and rates by inverse kinematics.
// After the move the winches hold the last lengths; the generator then predicts the free motion at
// those lengths (what the platform really does), so its residual oscillation is the physical one.
// start() runs the whole plan once (the move plus a hold window) to predict the cable tensions and
// refuses a plan whose tension falls below the minimum, naming the cable and the time.
// update(t) is the per-cycle call: fixed allocation, at most kMaxStepsPerUpdate RK4 steps.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/dynamics/internal_dynamics.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/motion/shaped_law.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

inline constexpr int kMaxStepsPerUpdate = 64;

struct Plan {
  Vec6<double> start = Vec6<double>::Zero();  // static equilibrium at the start (all six coordinates)
  Vec6<double> goal = Vec6<double>::Zero();   // static equilibrium at the goal
  CoordinateSplit controlled;                 // controlled coordinates = its dependent ones
  ShapedLaw motion;                           // u_IS(t), duration = T + ΔT
  double control_period = 1e-3;               // s
  int substeps = 1;                           // RK4 steps per control period
  double hold_time = 2.0;                     // s predicted after arrival, lengths held
  double min_tension = 1.0;                   // N; below it start() refuses the plan
  bool stream_tensions = false;               // compute τ in every update (costs one more evaluation)
};

enum class Phase { kIdle, kMoving, kHolding };

struct Setpoint {
  double t = 0.0;
  Phase phase = Phase::kIdle;
  Vec6<double> pose = Vec6<double>::Zero();
  Vec6<double> pose_rate = Vec6<double>::Zero();
  VecN<double> lengths;
  VecN<double> length_rates;
  VecN<double> tensions;  // when plan.stream_tensions
};

struct TensionPrediction {
  VecN<double> min_tension;             // per cable over the move and the hold window
  double min_tension_time[kMaxCables];  // s
  int worst_cable = -1;
  double worst_time = 0.0;
  VecF<double> residual_amplitude;      // per free coordinate: peak |ζ_f − ζ_f,goal| after arrival
  VecN<double> max_length_rate;         // per cable: peak |l̇| over the move (m/s), for the winch limits
  int steps = 0;
};

class SetpointGenerator {
 public:
  // Validates the plan, predicts tensions and residuals over the move and the hold window, and arms
  // the generator at t = 0. kSlackCable when a predicted tension drops below plan.min_tension
  // (prediction names the cable and the time); the generator then stays idle.
  Status start(const Robot& robot, const Plan& plan, TensionPrediction* prediction = nullptr);

  // Advances to the step at or just before t (t must not decrease; at most kMaxStepsPerUpdate steps)
  // and returns the setpoint there. On any error the generator stops (idle) and `out` is untouched.
  Status update(double t, Setpoint& out);

  Phase phase() const { return phase_; }
  double time() const { return t_; }

 private:
  struct State {
    VecF<double> zf, zf_dot;
  };
  Status derivative(double t, Phase phase, const State& x, State& dx, Vec6<double>* zeta_guess, bool tensions,
                    DynamicsOutput* out);
  Status pose_of(double t, Phase phase, const State& x, Vec6<double>& zeta, Vec6<double>& zeta_dot,
                 VecN<double>& zd_ddot);
  Status step();
  Status fill(Setpoint& out, bool tensions);

  const Robot* robot_ = nullptr;
  Plan plan_;
  Phase phase_ = Phase::kIdle;
  double t_ = 0.0;             // integration time, on the step grid
  double last_request_ = 0.0;  // the t of the last update(t), which must not decrease
  double h_ = 1e-3;
  State x_;
  VecN<double> held_lengths_;
  Vec6<double> last_pose_ = Vec6<double>::Zero();  // warm start for the held-lengths projection
  PoseKinematics<double> kin_;
};

}  // namespace cdpr
