// The calibration's experiment design: which equilibria to visit and how to excite each. Candidates
// cover the workspace region (host/config/workspace_region.hpp: the grid `cdpr workspace` maps) at the
// controlled coordinates' held values; each must be a stable equilibrium with every cable above the
// tension margin, and so must the point the excitation starts from. From them the poses are chosen
// greedily for information (D-optimal): each next pose maximises log det of the identification's
// information matrix Σ Jᵀ J / σ_f² + diag(1/σ_prior²), J = ∂f/∂p of its natural frequencies
// (row_model.hpp: the same Jacobian the fit uses), so no pose is spent where the frequencies say
// nothing new. The same log det for random sets of as many poses is reported beside it.
//
// The excitation, by the winches themselves: the platform is brought (shaped, no swing) to a point a
// short step (1 cm) from the pose, held, then moved to the pose by an unshaped trapezoid (STD_T,
// α = 0.5) as long as the shortest natural period. Its residual at frequency f is the step times
// |sinc(πfαT) sinc(πf(1−α)T)|: 0.4 at the highest mode, more below it, so the step leaves
// every mode ringing that its direction couples to (a direction along every controlled position
// coordinate couples to all of them in general); a shorter step excites more evenly but its
// acceleration (δ/(α(1−α)T²)) breaks the winch limits and, on elastic cables, the tensions. The move
// is planned and checked as every move is: the tensions (elastic cables) stay above the margin over
// the whole dry run and the cable speed and acceleration within the winch limits, or the pose is not
// used. After it the drives hold their positions and the free oscillation rings in the cable
// tensions, which the drives report as their torque.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/host/identification/identification.hpp"
#include "cdpr/host/sim/plant_settings.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr::host {

struct CalibrationSettings {
  int poses = 12;
  int grid = 9;  // candidates per horizontal axis and height (the workspace region's grid)
  // The region searched (m, each MIN MAX; empty: `cdpr workspace`'s default from the pulleys,
  // workspace_region.hpp). z is the range of the heights (three or more, grid / 3; two cables: grid).
  std::vector<double> x, y, z;
  std::uint64_t seed = 1;  // the random pose sets reported beside the chosen ones
  int random_sets = 20;
  // Chosen after the poses, in order of information, for those the visiting order's checks leave out:
  // by default every feasible candidate, so that the visit reaches --poses whenever the region can.
  int spares = 200;
  double step = 0.01;        // m: the excitation's step (along every controlled position coordinate)
  double step_time = 0.0;    // s: its trapezoid's duration (0: the pose's shortest natural period)
  double settle = 1.0;       // s held before the step (the shaped approach leaves little to settle)
  double record = 10.0;      // s of free oscillation recorded after the step (the paper: 10 s)
  double min_tension = 2.0;  // N: candidates with a cable below this are not visited
  IdentSettings ident;       // what is identified and how (tiers, σ, priors)
  // N, E·A of the cables (the robot file's sim section, as the tension prediction uses it); 0: rigid.
  // The drives measure unstretched lengths; the rigid model's are the stretched ones, l₀ (1 + T/EA).
  double ea = 0.0;
  // The cables and damping the plant model assumes (the robot file's sim section): the measured
  // frequencies are those of a platform on elastic cables, a little below the rigid model's
  // (I_zz came out 2.5-3.3 % high without this); each is re-expressed as the rigid model would see
  // it, × f_rigid / f_elastic of the robot calibrated. Used when ea > 0.
  PlantSettings plant;
  // N·m per drive, its rated torque (0x6076, read by the master at bring-up): a drive holding still
  // reports its cable's tension × drum radius / gear ratio in per mille of it (the winch's friction
  // does not act at rest, its static part is in σ_tension), so each pose's mean torque is a measured
  // tension. Empty or a 0 (a drive without 0x6076): the tensions are not used.
  std::vector<double> rated_torques;
  CalibrationSettings() {
    ident.tiers = {Tier::kCom, Tier::kInertia, Tier::kOffsets};
    ident.sigma_tension = 1.0;  // N: a winch's static friction at the cable, quantisation (0.1 N)
  }
};

// The refusals of a calibration's moves, counted by their cause (the status) with the first one's
// message in full: what a user reads when fewer poses than asked can be visited.
class RefusalTally {
 public:
  void add(const Error& e);
  int total() const { return total_; }
  // "3 for <the status's words> (the first: <its message>); 1 for ..."; "" when none.
  std::string text() const;

 private:
  struct Cause {
    Status status;
    int count;
    std::string first;
  };
  std::vector<Cause> causes_;
  int total_ = 0;
};

// What is wrong with the settings (kInvalidArgument, naming the setting and its range).
Error check_calibration_settings(const CalibrationSettings& s);

struct CalibrationPose {
  Vec6<double> pose = Vec6<double>::Zero();      // the equilibrium visited (the model's)
  Vec6<double> approach = Vec6<double>::Zero();  // where the excitation starts (controlled coordinates)
  VecN<double> lengths;                          // the model's cable lengths at the pose
  VecF<double> frequencies;                      // the model's natural frequencies there (Hz)
  double step_time = 0.0;                        // s: the excitation's trapezoid, as the check accepted it
  double gain = 0.0;                             // log det gained when it was chosen
};

struct CalibrationPlan {
  std::vector<CalibrationPose> poses;
  std::vector<CalibrationPose> spares;  // the next by information, in order (the design's log det is of `poses`)
  int candidates = 0;                   // grid points tried
  int feasible = 0;                     // of them: stable, taut, and the excitation's start as well
  int refused = 0;                      // of the best ones: the excitation refused by the program's check
  RefusalTally refusals;                // their causes
  double log_det = 0.0;                 // of the information matrix with the chosen poses
  double log_det_prior = 0.0;           // with the priors alone
  double log_det_random_mean = 0.0, log_det_random_max = 0.0;  // random sets of as many feasible poses
  double step_time = 0.0;  // s: the shortest excitation of the poses (each pose's: CalibrationPose::step_time)
};

// Whether the excitation from `from` to `to` (controlled coordinates), a trapezoid of T s, passes the
// program's check (the tensions and the winch limits over its dry run): its refusal, or ok; null: not checked.
using ExcitationCheck = std::function<Error(const Vec6<double>& from, const Vec6<double>& to, double T)>;

// kInvalidArgument for bad settings; kNoConvergence when fewer feasible candidates than poses exist.
Result<CalibrationPlan> plan_calibration(const Robot& robot, const CoordinateSplit& controlled,
                                         const CalibrationSettings& settings, const ExcitationCheck& check = {});

}  // namespace cdpr::host
