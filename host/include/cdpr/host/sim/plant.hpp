// The simulated robot: a 6-DoF rigid platform on elastic, tension-only cables, written from first
// principles (Newton–Euler about the centre of mass, a unit quaternion for the orientation, the
// gyroscopic term), independently of the model's K⊥ and M⊥, because it is their check.
//
// Each cable: its geometric length l and direction t from lib's swivel-pulley kinematics at the
// platform's pose, its unstretched length l₀ from the drive's position through the winch map, and
// tension τ = max(0, k(l − l₀) + c·l̇) with k = EA/l₀ and c = 2 ζ_c √(k m) (ζ_c: the damping ratio of
// one cable's axial mode with the platform's mass) acting on the rate of stretch l̇ − l̇₀ (a winch that
// pays out does not damp). The drives' lengths are linear over each step. The platform: gravity at G, the robot file's
// external wrench (a world-fixed force at a platform point, a world-fixed moment), the cables' pulls
// −τ t at their attachment points, and a small structural damping (−c_v v_G, −c_ω ω).
//
// Fixed-step RK4 with h chosen from the stiffest mode of the linearised elastic system
// (ω_max·h ≤ step_phase); slack events counted with cable and time. Host code (it uses Eigen's
// dynamic solvers at set-up), but integrate() does not allocate.
// (τ = max(0, k(l − l₀) + c(l̇ − l̇₀)): with l̇ in place of the stretch rate a winch paying out at
// 0.7 m/s put 500 N of damping on a stiff cable; a slow move at EA = 1e7 N showed it.)
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "cdpr/capacity.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/status.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/host/sim/plant_settings.hpp"

namespace cdpr::host {

struct SlackEvent {
  int cable = -1;
  double time = 0.0;  // s: when the cable went slack
};

class Plant {
 public:
  static constexpr int kMaxSlackEvents = 1024;
  // The plant at rest in the static equilibrium of the elastic cables at `unstretched` lengths, found
  // by Newton from `guess` (a pose near it: the rigid equilibrium). The step is chosen so that
  // substeps() steps fit one control period with ω_max·h ≤ step_phase. kInvalidArgument (naming
  // which) for bad settings; kNoConvergence/kSlackCable when there is no such rest.
  Error init(const Robot& robot, const PlantSettings& settings, double control_period, const VecN<double>& unstretched,
             const Vec6<double>& guess);

  // One RK4 step of h (normally step_size()) while the cables' unstretched lengths go linearly from
  // `from` to `to` (the drives' positions at the step's ends; the same array: held).
  Status integrate(const double* from, const double* to, double h);
  Status integrate(const double* held, double h) { return integrate(held, held, h); }

  // Puts the platform at `pose` (robot convention) moving with `twist` [v_P; ω]: a displacement
  // before a release, for free-oscillation experiments. The outputs follow at the next integrate().
  void set_state(const Vec6<double>& pose, const Vec6<double>& twist);

  double step_size() const { return h_; }
  int substeps() const { return substeps_; }
  double omega_max() const { return omega_max_; }  // rad/s, the stiffest linearised mode
  double time() const { return time_; }

  // The platform's pose [p; ε] in the robot's angle convention (P, not G), and twist [v_P; ω].
  // (ε on the principal branch of angles_from_rotation.)
  Vec6<double> pose() const;
  Vec6<double> twist() const;
  const VecN<double>& tensions() const { return tensions_; }
  const VecN<double>& lengths() const { return lengths_; }  // geometric (stretched) lengths
  bool slack(int i) const { return slack_[i]; }
  // Taut-to-slack transitions since init; the first kMaxSlackEvents are kept.
  int slack_count() const { return slack_count_; }
  const SlackEvent& slack_event(int k) const { return events_[k]; }
  // Kinetic + gravitational + external-force potential + elastic energy (J), for the drift check
  // (conserved with both dampings off and the lengths held, when the external moment is zero).
  double energy(const double* unstretched) const;

  // The linearised plant about its current state (a rest), 12 × 12 in [δr_G, δθ, v_G, ω], by
  // central differences: for the test that its slow eigenvalues are the model's modes.
  Eigen::MatrixXd linearised(const double* unstretched) const;

 private:
  struct State {
    Vec3<double> r;        // G, world
    Eigen::Quaterniond q;  // platform → world
    Vec3<double> v;        // v_G
    Vec3<double> w;        // ω, world
  };
  struct Rate {
    Vec3<double> r, v, w;
    Eigen::Quaterniond q;  // q̇ (not unit)
  };
  // What the rates need of the cables at a state: each one's unit vector t (eq. 1-2), lever arm
  // a − r_G and length; with R. It depends on the state only, not on the lengths paid out.
  struct Geometry {
    Mat3<double> R;
    Vec3<double> t[kMaxCables], lever[kMaxCables];
    double length[kMaxCables];
  };
  Status geometry(const State& x, Geometry& g) const;
  // The tensions (cables only pull) from the geometry, the unstretched lengths l0 and their rates.
  void cable_tensions(const State& x, const Geometry& g, const double* l0, const double* l0_rate, double* tau) const;
  void rates(const State& x, const Geometry& g, const double* tau, Rate& dx) const;
  // `l0` the unstretched lengths, `l0_rate` their rates (nullptr: held).
  Status forces(const State& x, const double* l0, const double* l0_rate, Rate& dx, double* tensions,
                double* lengths) const;
  State displaced(const State& x, const Eigen::Matrix<double, 12, 1>& d) const;
  // The rest of the elastic cables near `guess` (Newton), and the step from the stiffest mode there.
  Error rest(const double* l0, const Vec6<double>& guess, State& x) const;
  void choose_step(const double* l0, double control_period);
  void bind(const Robot& robot, const PlantSettings& settings);  // the robot, settings and what follows from them
  Vec6<double> pose_of(const State& x) const;
  Vec6<double> pose_at(const State& x, const Mat3<double>& R) const;  // R: x.q as a matrix

  const Robot* robot_ = nullptr;
  PlantSettings settings_;
  State x_;
  // The geometry at x_ from the end of the last step: the next step's first stage reuses it.
  Geometry at_x_;
  bool at_x_valid_ = false;
  Mat3<double> inertia_inverse_ = Mat3<double>::Identity();  // about G, platform frame
  double h_ = 1e-4, omega_max_ = 0.0, time_ = 0.0;
  int substeps_ = 1;
  VecN<double> tensions_, lengths_;
  bool slack_[kMaxCables] = {};
  int slack_count_ = 0;
  SlackEvent events_[kMaxSlackEvents];
};

}  // namespace cdpr::host
