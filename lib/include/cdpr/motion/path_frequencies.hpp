// Natural frequencies along a straight path of the controlled coordinates (the paper's Fig. 6):
// at each sample, the static equilibrium with the controlled coordinates given and the modes there.
// Continuation: each sample's free coordinates start from the previous equilibrium. Storage is the
// caller's (an array of `count` samples), so this runs on the target as well.
#pragma once

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/motion/straight_path.hpp"

namespace cdpr {

struct PathSample {
  double s = 0.0;  // path parameter in [0, 1]
  Vec6<double> pose = Vec6<double>::Zero();
  VecN<double> tensions;
  VecN<double> lengths;
  VecF<double> frequencies_hz;  // ascending
  bool stable = false;
};

struct PathFrequencies {
  int count = 0;       // samples analysed (all of them on kOk)
  double f_min = 0.0;  // over all modes and samples
  double f_max = 0.0;
  int failed_sample = -1;  // index of the sample that failed, if any
};

// `samples` must hold `count` ≥ 2 entries. Fails with the first sample's failing status (and
// `result.failed_sample` set) when a sample has no stable equilibrium with all cables taut.
Status analyse_path(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& from,
                    const Vec6<double>& to, AngleLaw law, int count, PathSample* samples, PathFrequencies& result,
                    const AnalysisOptions& options = {});

}  // namespace cdpr
