// A free-oscillation experiment on the simulated robot, as the paper's Section V-A ran them on the
// prototype: the plant (elastic cables, host/sim/plant.hpp) held at cable lengths, the platform
// displaced from its rest and released, the positions of markers on the platform recorded at a
// motion-capture rate with Gaussian noise on every coordinate. Beside the record: the rigid model's
// analysis at the same lengths (the frequencies to compare with) and the model's mode shapes as the
// markers see them (for pairing by MAC).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/model/robot.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"
#include "cdpr/host/sim/plant_settings.hpp"

namespace cdpr::host {

struct FreeOscillationSettings {
  double duration = 10.0;             // s (the paper: 10 s)
  double rate = 100.0;                // Hz (the paper's VICON: 100 Hz)
  double noise = 0.1e-3;              // m, σ of each marker coordinate (the paper: ±0.2 mm)
  double displacement = 1e-3;         // m, the largest marker displacement at the release (the linear regime:
                                      //   at 8 mm the plant rings up to 2 % below its linearised frequencies)
  std::uint64_t seed = 1;             // the displacement's mix of modes and the noise
  std::vector<Vec3<double>> markers;  // platform frame (from P); empty: default_markers()
  PlantSettings plant;
};

struct FreeOscillationExperiment {
  EquilibriumAnalysis model;                 // the rigid model at the lengths: its frequencies
  OscillationRecord record;                  // t, m1_x, m1_y, m1_z, m2_x, …
  Eigen::MatrixXcd model_shapes;             // channels × λ: the model's modes at the markers (real)
  Vec6<double> rest = Vec6<double>::Zero();  // the plant's rest (elastic cables)
  Vec6<double> released = Vec6<double>::Zero();
  double min_tension = 0.0;  // N, over the record
  int slack_events = 0;      // a release that slackened a cable is not a free oscillation
};

// Five markers spread over the platform: the attachments' centroid and four points at the
// attachments' radius from it, below and around (the paper tracked 5).
std::vector<Vec3<double>> default_markers(const Robot& robot);

// A platform-fixed marker's world position at `pose` (robot convention).
Vec3<double> marker_position(const Robot& robot, const Vec6<double>& pose, const Vec3<double>& marker);

// kInvalidArgument for bad settings; the model's or the plant's status otherwise (the message says which).
Result<FreeOscillationExperiment> run_free_oscillation(const Robot& robot, const VecN<double>& lengths,
                                                       const Vec6<double>& guess,
                                                       const FreeOscillationSettings& settings);

}  // namespace cdpr::host
