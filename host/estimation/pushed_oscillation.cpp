#include "cdpr/host/estimation/pushed_oscillation.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "cdpr/host/sim/plant.hpp"

namespace cdpr::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The hand's force profile at time s into a push: 0 → 1 (half cosine) over `rise`, 1 over `hold`,
// 1 → 0 (half cosine) over `release`, then 0.
double profile(const PushSettings& p, double s) {
  if (s <= 0.0) return 0.0;
  if (s < p.rise) return 0.5 * (1.0 - std::cos(kPi * s / p.rise));
  s -= p.rise;
  if (s < p.hold) return 1.0;
  s -= p.hold;
  if (s < p.release) return 0.5 * (1.0 + std::cos(kPi * s / p.release));
  return 0.0;
}

// The plant's slowest `count` oscillation frequencies at its rest (Hz, ascending).
std::vector<double> linearised_hz(const Plant& plant, const VecN<double>& lengths, int count) {
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(plant.linearised(lengths.data()), false);
  std::vector<double> f;
  for (int k = 0; k < 12; ++k)
    if (eig.eigenvalues()[k].imag() > 1e-9) f.push_back(eig.eigenvalues()[k].imag() / (2.0 * kPi));
  std::sort(f.begin(), f.end());
  if (static_cast<int>(f.size()) > count) f.resize(count);
  return f;
}

}  // namespace

Result<PushedOscillationExperiment> run_pushed_oscillation(const Robot& robot_in, const VecN<double>& lengths,
                                                           const Vec6<double>& guess, const FreeOscillationSettings& s,
                                                           const PushSettings& p) {
  if (p.pushes < 1 || p.pushes > 1000 || !(p.lead >= 0.0) || !(p.rise > 0.0) || !(p.hold >= 0.0) ||
      !(p.release > 0.0) || !(p.free > 0.0) || !(p.displacement > 0.0) || !(s.rate > 0.0) || !(s.noise >= 0.0))
    return make_error(Status::kInvalidArgument,
                      "pushes: 1 to 1000 pushes; rise, release, free time, displacement and rate positive");
  const double push_time = p.rise + p.hold + p.release + p.free;
  const double duration = p.lead + p.pushes * push_time;
  if (duration * s.rate + 1 > 1e7) return make_error(Status::kInvalidArgument, "pushes: more than 1e7 samples");
  const std::vector<Vec3<double>> markers = s.markers.empty() ? default_markers(robot_in) : s.markers;
  PushedOscillationExperiment out;
  Status st = analyse_at_lengths(robot_in, lengths, guess, AnalysisOptions{}, out.model);
  if (st != Status::kOk) return make_error(st, "the rigid model's equilibrium at these lengths");
  if (!out.model.modal.stable) return make_error(Status::kUnstable, "the rigid model's equilibrium is unstable");
  // The plant reads the robot's external wrench at every step (it keeps a reference to the robot):
  // the hand is that wrench, on a copy of the robot.
  Robot robot = robot_in;
  const int per_sample = std::max(1, static_cast<int>(std::ceil((1.0 / s.rate) / 1e-3 - 1e-9)));
  Plant plant;
  if (const Error e = plant.init(robot, s.plant, 1.0 / (s.rate * per_sample), lengths, out.model.pose)) return e;
  const int lambda = out.model.modal.lambda;
  out.plant_hz = linearised_hz(plant, lengths, lambda);
  // A push's size: the force that moves a mass-spring of the slowest mode by `displacement`.
  const double w1 = 2.0 * kPi * out.model.modal.frequencies_hz[0];
  const double force = robot.mass * w1 * w1 * p.displacement;
  Vec3<double> centre = Vec3<double>::Zero();
  for (int i = 0; i < robot.n; ++i) centre += robot.cables[i].attachment;
  centre /= robot.n;
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Vec3<double>> direction(p.pushes), point(p.pushes);
  for (int k = 0; k < p.pushes; ++k) {
    Vec3<double> d(normal(rng), normal(rng), 0.3 * normal(rng));  // a hand pushes mostly sideways
    direction[k] = force * d.normalized();
    point[k] = centre + Vec3<double>(0.1 * normal(rng), 0.1 * normal(rng), 0.05 * normal(rng));  // and turns it
    out.contact_start.push_back(p.lead + k * push_time);
    out.contact_end.push_back(out.contact_start.back() + p.rise + p.hold + p.release);
  }
  const int samples = static_cast<int>(std::floor(duration * s.rate + 1e-9)) + 1;
  OscillationRecord& r = out.record;
  for (std::size_t k = 0; k < markers.size(); ++k)
    for (const char* axis : {"x", "y", "z"}) r.names.push_back(fmt::format("m{}_{}", k + 1, axis));
  r.t.resize(samples);
  r.y.resize(samples, static_cast<Eigen::Index>(3 * markers.size()));
  out.min_tension = plant.tensions().head(robot.n).minCoeff();
  const double h = plant.step_size();
  for (int k = 0; k < samples; ++k) {
    for (int q = 0; k > 0 && q < per_sample * plant.substeps(); ++q) {
      const double now = plant.time() + 0.5 * h;  // the force at the step's middle
      const int push = std::min(p.pushes - 1, static_cast<int>(std::floor(std::max(0.0, now - p.lead) / push_time)));
      robot.wrench.force = profile(p, now - out.contact_start[push]) * direction[push];
      robot.wrench.point = point[push];
      st = plant.integrate(lengths.data(), h);
      if (st != Status::kOk) return make_error(st, fmt::format("the plant at {:.3f} s", plant.time()));
      out.min_tension = std::min(out.min_tension, plant.tensions().head(robot.n).minCoeff());
    }
    const Vec6<double> pose = plant.pose();
    r.t[k] = k / s.rate;
    for (std::size_t m = 0; m < markers.size(); ++m) {
      const Vec3<double> x = marker_position(robot, pose, markers[m]);
      for (int a = 0; a < 3; ++a) r.y(k, 3 * m + a) = x[a] + s.noise * normal(rng);
    }
  }
  out.slack_events = plant.slack_count();
  return out;
}

}  // namespace cdpr::host
