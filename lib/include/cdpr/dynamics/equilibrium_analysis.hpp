// The paper's procedure of Section V-A in one call: static equilibrium (from lengths or from the
// controlled coordinates), then M⊥₀, K⊥₀ and the natural frequencies there, keeping the stable
// equilibrium nearest the guess when Newton lands on an unstable one.
#pragma once

#include "cdpr/capacity.hpp"
#include "cdpr/dynamics/free_motion.hpp"
#include "cdpr/dynamics/modal_analysis.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/kinematics/pose_kinematics.hpp"
#include "cdpr/statics/equilibrium.hpp"

namespace cdpr {

struct AnalysisOptions {
  NewtonOptions newton;
  // When the first equilibrium found is unstable (or Newton fails), restart from the guess with
  // its free angles perturbed by ±restart_angle (at most 2^3 restarts) and keep the stable
  // equilibrium nearest the guess.
  bool search_stable = true;
  double restart_angle = 0.25;  // rad
  // Free coordinates for the modal analysis: chosen for conditioning unless given.
  bool choose_free_coordinates = true;
  CoordinateSplit free_coordinates;
};

struct EquilibriumAnalysis {
  Vec6<double> pose = Vec6<double>::Zero();
  VecN<double> tensions;
  VecN<double> lengths;
  NewtonReport report;
  int restarts = 0;      // restarts used to find a stable equilibrium
  int slack_cable = -1;  // on kSlackCable: the cable with the lowest tension (and
                         //   `tensions`: what the cables would have to pull there)
  FreeMotion<double> free_motion;
  ModalAnalysis modal;
};

// M⊥₀, K⊥₀ and modes at a known equilibrium (pose, tensions, kinematics).
Status analyse_free_motion(const Robot& robot, const PoseKinematics<double>& kin, const VecN<double>& tensions,
                           const AnalysisOptions& options, EquilibriumAnalysis& out);

// Equilibrium from lengths, then modes. kUnstable when only unstable equilibria were found.
Status analyse_at_lengths(const Robot& robot, const VecN<double>& lengths, const Vec6<double>& guess,
                          const AnalysisOptions& options, EquilibriumAnalysis& out);

// Equilibrium with ζ[controlled.dependent_at(k)] held at their values in `pose`, then modes.
Status analyse_at_controlled(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& pose,
                             const AnalysisOptions& options, EquilibriumAnalysis& out);

}  // namespace cdpr
