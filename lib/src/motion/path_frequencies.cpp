#include "cdpr/motion/path_frequencies.hpp"

namespace cdpr {

Status analyse_path(const Robot& robot, const CoordinateSplit& controlled, const Vec6<double>& from,
                    const Vec6<double>& to, AngleLaw law, int count, PathSample* samples, PathFrequencies& result,
                    const AnalysisOptions& options) {
  result = PathFrequencies{};
  if (count < 2 || samples == nullptr || controlled.n != robot.n) return Status::kInvalidArgument;
  if (!from.allFinite() || !to.allFinite()) return Status::kNotFinite;
  Vec6<double> previous = from;
  double f_min = 0.0, f_max = 0.0;
  for (int k = 0; k < count; ++k) {
    const double s = static_cast<double>(k) / (count - 1);
    Vec6<double> guess = straight_path_pose(from, to, s, controlled, law);
    if (k > 0) {
      for (int j = 0; j < controlled.free_count(); ++j) guess[controlled.free_at(j)] = previous[controlled.free_at(j)];
    }
    EquilibriumAnalysis a;
    const Status st = analyse_at_controlled(robot, controlled, guess, options, a);
    if (st != Status::kOk) {
      result.failed_sample = k;
      result.count = k;
      return st;
    }
    PathSample& out = samples[k];
    out.s = s;
    out.pose = a.pose;
    out.tensions = a.tensions;
    out.lengths = a.lengths;
    out.frequencies_hz = a.modal.frequencies_hz;
    out.stable = a.modal.stable;
    previous = a.pose;
    const double lo = a.modal.frequencies_hz[0];
    const double hi = a.modal.frequencies_hz[a.modal.lambda - 1];
    f_min = k == 0 ? lo : (lo < f_min ? lo : f_min);
    f_max = k == 0 ? hi : (hi > f_max ? hi : f_max);
  }
  result.count = count;
  result.f_min = f_min;
  result.f_max = f_max;
  return Status::kOk;
}

}  // namespace cdpr
