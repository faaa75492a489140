#include "cdpr/host/estimation/free_oscillation.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "cdpr/kinematics/constraint_manifold.hpp"
#include "cdpr/model/rotation.hpp"
#include "cdpr/host/sim/plant.hpp"

namespace cdpr::host {
Vec3<double> marker_position(const Robot& robot, const Vec6<double>& pose, const Vec3<double>& m) {
  return pose.head<3>() + rotation_matrix(robot.angles, Vec3<double>(pose.tail<3>())) * m;
}

namespace {

// The markers' coordinates for a pose displacement δζ at `pose`, to first order (central differences).
Eigen::VectorXd marker_displacement(const Robot& robot, const Vec6<double>& pose, const Vec6<double>& d,
                                    const std::vector<Vec3<double>>& markers) {
  const double h = 1e-6 / std::max(1e-12, d.norm());
  Eigen::VectorXd out(3 * markers.size());
  for (std::size_t k = 0; k < markers.size(); ++k)
    out.segment<3>(3 * k) =
        (marker_position(robot, pose + h * d, markers[k]) - marker_position(robot, pose - h * d, markers[k])) /
        (2.0 * h);
  return out;
}

}  // namespace

std::vector<Vec3<double>> default_markers(const Robot& robot) {
  Vec3<double> centre = Vec3<double>::Zero();
  for (int i = 0; i < robot.n; ++i) centre += robot.cables[i].attachment;
  centre /= robot.n;
  double r = 0.0;
  for (int i = 0; i < robot.n; ++i) r = std::max(r, (robot.cables[i].attachment - centre).norm());
  r = std::max(r, 0.02);
  return {centre, centre + Vec3<double>(r, 0, 0), centre + Vec3<double>(-0.5 * r, 0.866 * r, 0),
          centre + Vec3<double>(-0.5 * r, -0.866 * r, 0), centre + Vec3<double>(0, 0, -r)};
}

Result<FreeOscillationExperiment> run_free_oscillation(const Robot& robot, const VecN<double>& lengths,
                                                       const Vec6<double>& guess, const FreeOscillationSettings& s) {
  if (!(s.duration > 0.0) || !(s.rate > 0.0) || !(s.noise >= 0.0) || !(s.displacement > 0.0) ||
      !std::isfinite(s.duration * s.rate * s.noise * s.displacement)) {
    return make_error(Status::kInvalidArgument,
                      "free oscillation: duration, rate and displacement must be positive, noise non-negative");
  }
  if (s.duration * s.rate + 1 > 1e7) {
    return make_error(Status::kInvalidArgument, "free oscillation: more than 1e7 samples");
  }
  const std::vector<Vec3<double>> markers = s.markers.empty() ? default_markers(robot) : s.markers;
  if (markers.empty() || markers.size() > 64) {
    return make_error(Status::kInvalidArgument, "free oscillation: 1 to 64 markers");
  }
  FreeOscillationExperiment out;
  Status st = analyse_at_lengths(robot, lengths, guess, AnalysisOptions{}, out.model);
  if (st != Status::kOk) {
    return make_error(st, "the rigid model's equilibrium at these lengths");
  }
  if (!out.model.modal.stable) {
    return make_error(Status::kUnstable, "the rigid model's equilibrium at these lengths is unstable");
  }
  // Whole control periods of at most 1 ms per sample.
  const int per_sample = std::max(1, static_cast<int>(std::ceil((1.0 / s.rate) / 1e-3 - 1e-9)));
  const double period = 1.0 / (s.rate * per_sample);
  Plant plant;
  if (const Error e = plant.init(robot, s.plant, period, lengths, out.model.pose)) {
    return make_error(e.status, e.message);
  }
  out.rest = plant.pose();

  // The release: every mode excited, with random signs and sizes between 1/2 and 1 of the others
  // (a hand does not excite one mode alone), scaled to the requested largest marker displacement.
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> size(0.5, 1.0);
  const int lambda = out.model.modal.lambda;
  const int channels = static_cast<int>(3 * markers.size());
  out.model_shapes.resize(channels, lambda);
  Vec6<double> d = Vec6<double>::Zero();
  for (int j = 0; j < lambda; ++j) {
    const Vec6<double> mode = out.model.free_motion.J_perp.leftCols(lambda) * out.model.modal.modes.col(j).head(lambda);
    const Eigen::VectorXd at_markers = marker_displacement(robot, out.model.pose, mode, markers);
    const double big = at_markers.cwiseAbs().maxCoeff();
    out.model_shapes.col(j) = (at_markers / big).cast<std::complex<double>>();
    d += (rng() % 2 ? 1.0 : -1.0) * size(rng) * mode / big;
  }
  d *= s.displacement / marker_displacement(robot, out.rest, d, markers).cwiseAbs().maxCoeff();
  // On the manifold of the rest's (stretched) lengths: a tangent step alone would stretch stiff cables
  // by its second-order term (10 mm at 1.4 m: 36 µm, 250 N at EA 1e7) and bounce them slack.
  out.released = out.rest + d;
  {
    PoseKinematics<double> kin;
    Vec6<double> on = out.released;
    const VecN<double> stretched = plant.lengths();
    if (solve_dependent_coordinates(robot, stretched, out.model.free_motion.split, on, kin) != Status::kOk) {
      return make_error(Status::kNoConvergence,
                        "the displaced pose is not reachable at the rest's cable lengths (try a smaller displacement)");
    }
    out.released = on;
  }
  plant.set_state(out.released, Vec6<double>::Zero());

  const int samples = static_cast<int>(std::floor(s.duration * s.rate + 1e-9)) + 1;
  OscillationRecord& r = out.record;
  r.names.clear();
  for (std::size_t k = 0; k < markers.size(); ++k)
    for (const char* axis : {"x", "y", "z"}) r.names.push_back(fmt::format("m{}_{}", k + 1, axis));
  r.t.resize(samples);
  r.y.resize(samples, channels);
  std::normal_distribution<double> noise(0.0, 1.0);
  out.min_tension = plant.tensions().head(robot.n).minCoeff();
  const int slack_before = plant.slack_count();
  const double h = plant.step_size();
  for (int k = 0; k < samples; ++k) {
    if (k > 0)
      for (int p = 0; p < per_sample; ++p)
        for (int sub = 0; sub < plant.substeps(); ++sub) {
          st = plant.integrate(lengths.data(), h);
          if (st != Status::kOk) {
            return make_error(st, fmt::format("the plant at {:.3f} s", plant.time()));
          }
          out.min_tension = std::min(out.min_tension, plant.tensions().head(robot.n).minCoeff());
        }
    const Vec6<double> pose = plant.pose();
    r.t[k] = k / s.rate;
    for (std::size_t m = 0; m < markers.size(); ++m) {
      const Vec3<double> p = marker_position(robot, pose, markers[m]);
      for (int a = 0; a < 3; ++a) r.y(k, 3 * m + a) = p[a] + s.noise * noise(rng);
    }
  }
  out.slack_events = plant.slack_count() - slack_before;
  return out;
}

}  // namespace cdpr::host
