// Cable-length setpoints every control cycle (Section VI, eq. 61 and 65-68):
//   shaped law u_IS(t) → controlled coordinates ζ_d(t) = ζ_d,s + (ζ_d,e − ζ_d,s) u_IS(t)
//   → free coordinates ζ_f(t) by fixed-step integration of the internal dynamics from rest at
//     equilibrium → cable lengths and rates by inverse kinematics.
// At the end of the law the cable rates are not zero: l = l(ζ_d, ζ_f) and the free coordinates still
// swing (l̇ = J_f ζ̇_f). The winches then come to rest together on a short ramp of constant
// deceleration (phase kArriving, at most plan.arrival_deceleration on any cable) instead of a
// velocity step, and hold those lengths (kHolding); the generator predicts the free motion at the
// prescribed lengths throughout (what the platform really does), so its residual is the physical one.
//
// Integration: Adams–Bashforth of order 4, started by Bogacki–Shampine 3(2). A step costs one
// evaluation of the model, at the new state, and that evaluation is also the cycle's output (pose,
// lengths, rates, tensions): no separate inverse kinematics. The law's acceleration ζ̈_d jumps at its
// corners (LawCorners); a step is cut there, so each piece sees a smooth ζ̈_d and the method keeps
// its order (a fixed step straddling a jump errs by O(h): at 1 kHz that moved Section VI's predicted
// residual by 4 %). A multistep formula needs the derivatives at the last grid points on the same
// smooth stretch: after a start, a corner, a phase change or a stop the next three steps are
// Bogacki–Shampine ones (three evaluations, its last stage the derivative at the new state, "first
// same as last"). At h·ω ≈ 0.014 (1 kHz, 2.2 Hz) the stream is within 2e-10 m of the converged one
// on Section VI's move (Bogacki–Shampine alone: 1.9e-9 m, at three times the evaluations); the
// planner picks substeps that keep h·ω_max ≤ 0.05, well inside both methods' stability regions.
//
// check_and_arm() runs the whole plan once through process() itself, on the control-period grid (the move
// plus a hold window), predicting the tensions and the residual, and handing every setpoint to an
// optional observer (the controller's limit checks see exactly what the cycle will stream); it
// refuses a plan whose tension falls below the minimum, naming the cable and the time. arm() starts
// a plan without the dry run (one already checked). process(t) is the per-period call: fixed
// allocation, at most kMaxStepsPerPeriod steps. stop() turns the move into a shaped stop.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/dynamics/cable_elasticity.hpp"
#include "cdpr/dynamics/internal_dynamics.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/motion/shaped_law.hpp"
#include "cdpr/status.hpp"

namespace cdpr {

inline constexpr int kMaxStepsPerPeriod = 64;
inline constexpr int kMaxPiecesPerStep = 4;  // a step is cut at up to 3 corners of the law

struct Plan {
  Vec6<double> start = Vec6<double>::Zero();  // static equilibrium at the start (all six coordinates)
  Vec6<double> goal = Vec6<double>::Zero();   // static equilibrium at the goal
  CoordinateSplit controlled;                 // controlled coordinates = its dependent ones
  // The point whose controlled coordinates the law moves (P→C, platform frame; zero: P itself). The
  // generator integrates the internal dynamics with C prescribed (the robot re-expressed about C,
  // kinematics/platform_origin.hpp); start, goal and every setpoint's pose stay P's.
  Vec3<double> controlled_point = Vec3<double>::Zero();
  ShapedLaw motion;                   // u_IS(t), duration = T + ΔT
  double control_period = 1e-3;       // s
  int substeps = 1;                   // integration steps per control period
  double hold_time = 2.0;             // s predicted after arrival, lengths held
  double min_tension = 1.0;           // N; below it check_and_arm() refuses the plan
  double arrival_deceleration = 2.0;  // m/s²: the winches' ramp to rest at arrival (0: a step)
  bool stream_tensions = false;       // compute τ in every update (costs one more evaluation)
  // The cables' elasticity the dry run's tension prediction assumes (rigid: the internal dynamics'
  // tensions, the paper's model; elastic: those filtered through the cables' axial dynamics,
  // dynamics/cable_elasticity.hpp, which is what check_and_arm() then judges the plan by).
  CableElasticity elasticity;
};

// kMoving: the law drives ζ_d; kArriving: the winches ramp from their rates to rest; kHolding: at rest.
enum class Phase { kIdle, kMoving, kArriving, kHolding };

struct Setpoint {
  double t = 0.0;
  Phase phase = Phase::kIdle;
  Vec6<double> pose = Vec6<double>::Zero();
  Vec6<double> pose_rate = Vec6<double>::Zero();
  VecN<double> lengths;
  VecN<double> length_rates;
  VecN<double> tensions;          // when plan.stream_tensions (rigid cables: the internal dynamics)
  VecN<double> elastic_tensions;  // in the dry run of a plan with elastic cables (what it is judged by)
};

// What TensionPrediction::residual_amplitude is, as every output names it (text and JSON).
inline constexpr char kResidualDefinition[] = "peak |free coordinate - its goal value| after arrival";

struct TensionPrediction {
  VecN<double> min_tension;             // per cable over the move and the hold window (elastic when
  double min_tension_time[kMaxCables];  //   the plan's cables are), s; what the plan is judged by
  VecN<double> rigid_min_tension;       // the same with rigid cables (the internal dynamics alone)
  double rigid_min_tension_time[kMaxCables];
  bool elastic = false;                           // whether min_tension accounts for the cables' axial dynamics
  double required = 0.0;                          // N: what min_tension had to clear (the plan's minimum, plus
                                                  //   the elastic model's margin when elastic)
  double axial_hz_min = 0.0, axial_hz_max = 0.0;  // the cables' axial frequencies along the move
  int worst_cable = -1;
  double worst_time = 0.0;
  // Per free coordinate: peak |ζ_f − ζ_f,goal| after arrival (the one residual every output reports:
  // cdpr plan, tune, cdpr-sim beside its plant's, the PLAN channel).
  VecF<double> residual_amplitude;
  VecN<double> start_lengths;    // the first setpoint (the plan's start)
  VecN<double> held_lengths;     // what the winches hold after the move (the next move starts here)
  int steps = 0;                 // control periods predicted
  int diverged_coordinate = -1;  // on kDiverged: the free coordinate that ran away (0..5)
  double diverged_time = 0.0;    //   and when (s)
};

// A setpoint as the cables' axial dynamics see it (the elastic filter's sample, the dry run's and
// its tests' one mapping): R and Ξ at its pose, `tensions` the rigid ones, and the lengths the drives
// are sent (whole encoder counts with CSP drives).
void elastic_sample(const Robot& robot, const CableElasticity& e, const Mat3<double>& R, const MatN6<double>& Xi,
                    const VecN<double>& tensions, const Setpoint& s, ElasticSample& out);

// Sees every setpoint of a dry run, in order, as the cycle would stream them. A status other than
// kOk ends the dry run, and check_and_arm() returns it. (Not pure virtual: an abstract class would make the
// firmware reference __cxa_pure_virtual.)
class SetpointObserver {
 public:
  virtual Status observe(const Setpoint&) { return Status::kOk; }

 protected:
  ~SetpointObserver() = default;
};

class SetpointGenerator {
 public:
  // Validates the plan, predicts tensions and residuals over the move and the hold window, and arms
  // the generator at t = 0. kSlackCable when a predicted tension drops below plan.min_tension
  // (prediction names the cable and the time); the generator then stays idle. The dry run is the
  // stream itself: process(k · control_period) for k = 0, 1, ...; `observer` sees each setpoint.
  Status check_and_arm(const Robot& robot, const Plan& plan, TensionPrediction* prediction = nullptr,
                       SetpointObserver* observer = nullptr);

  // Arms a plan at t = 0 without the dry run (for a plan check_and_arm() has already accepted).
  Status arm(const Robot& robot, const Plan& plan);

  // Advances to the step at or just before t (t must not decrease; at most kMaxStepsPerPeriod steps)
  // and returns the setpoint there. On any error the generator stops (idle) and `out` is untouched.
  Status process(double t, Setpoint& out);

  // A shaped stop along the path, from the time of the last update: the base law decelerates at its
  // own acceleration and the shaper spreads the deceleration over ΔT, as it spread the start (see
  // ShapedLaw::stop_at). The move then ends at rest short of the goal and the lengths are held.
  // kWrongState unless moving.
  Status stop();

  Phase phase() const { return phase_; }
  // After kDiverged: the free coordinate (0..5) that ran away and when; -1 otherwise.
  int diverged_coordinate() const { return diverged_coordinate_; }
  double diverged_time() const { return diverged_time_; }
  double time() const { return t_; }
  bool stopping() const { return plan_.motion.stop_at < kNoStop; }
  const Plan& plan() const { return plan_; }

 private:
  struct State {
    VecF<double> zf, zf_dot;
  };
  // The model at one state: the derivative, and (for an output state) what the cycle streams.
  struct Evaluation {
    State dx;
    Vec6<double> zeta = Vec6<double>::Zero(), zeta_dot = Vec6<double>::Zero();
    VecN<double> lengths, length_rates, tensions;
    Mat3<double> R = Mat3<double>::Identity();  // the pose's rotation and H (for the output's pose of P)
    Mat3<double> H = Mat3<double>::Identity();
    MatN6<double> Xi;  // in the dry run: Ξ, for the cables' axial dynamics
  };
  Status validate(const Robot& robot, const Plan& plan) const;
  void reset();
  // `accel_t`: where the law's acceleration is sampled (inside the current piece).
  Status evaluate(double t, double accel_t, Phase phase, const State& x, bool output, Evaluation& e);
  // With the lengths prescribed (arriving, holding) it also leaves kin_ at the pose and returns the
  // free-motion bases there.
  Status pose_of(double t, double accel_t, Phase phase, const State& x, Vec6<double>& zeta, Vec6<double>& zeta_dot,
                 VecN<double>& zd_ddot, Mat6F<double>& J_perp, Mat6F<double>& Xi_perp);
  double accel_time_after(double t);  // inside the piece that starts at t
  Status output_at_now();
  Status piece(double b);
  Status adams_piece(double b);
  Status finish_piece(double b);
  int runaway(const State& x) const;  // the index j of a free coordinate that has run away, or -1
  Status diverged(const State& x, double t, Status otherwise);
  Status integrate_step();
  void fill(Setpoint& out) const;
  Status arrive();  // at the end of the law: the ramp from the cable rates there to rest
  void arrival_at(double t, double accel_t, VecN<double>& lengths, VecN<double>& rates, VecN<double>& accel) const;
  double next_corner(double t);  // of the law (moving) or of the arrival ramp

  Robot robot_;  // the caller's robot re-expressed about the plan's controlled point
  Plan plan_;    // as given (P's poses)
  Vec6<double> start_c_ = Vec6<double>::Zero(), goal_c_ = Vec6<double>::Zero();  // C's poses
  int diverged_coordinate_ = -1;
  double diverged_time_ = 0.0;
  Phase phase_ = Phase::kIdle;
  double t_ = 0.0;             // integration time, on the step grid
  double last_request_ = 0.0;  // the t of the last process(t), which must not decrease
  double h_ = 1e-3;
  bool dry_run_ = false;  // tensions at every output state
  State x_;
  Evaluation now_;  // at (t_, x_): the output, and the first stage of the next step
  // The derivatives at the last three grid points before t_ (newest first), all on the law's current
  // smooth stretch: `history_count_` of them are valid.
  State history_[3];
  int history_count_ = 0;
  LawCorners corners_;
  ShapedLawPiece law_piece_;  // the law on the current piece (re-fitted whenever the law changes)
  // The arrival ramp: from `arrival_lengths_` at `arrival_t0_`, each cable decelerates from its rate
  // to rest in the common `arrival_duration_`.
  double arrival_t0_ = 0.0, arrival_duration_ = 0.0;
  VecN<double> arrival_lengths_, arrival_rates_;
  // Warm start for the prescribed-lengths projection: the last output pose, its rate, acceleration
  // and time, and J⊥ there (no columns: none yet; the acceleration is then not used either).
  Vec6<double> last_pose_ = Vec6<double>::Zero(), last_pose_rate_ = Vec6<double>::Zero();
  Vec6<double> last_pose_accel_ = Vec6<double>::Zero();
  Mat6F<double> last_J_perp_;
  double last_pose_t_ = 0.0;
  PoseKinematics<double> kin_;
};

}  // namespace cdpr
