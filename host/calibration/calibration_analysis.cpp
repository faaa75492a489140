#include "cdpr/host/calibration/calibration_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/estimation/pencil_estimator.hpp"
#include "cdpr/host/sim/plant.hpp"

namespace cdpr::host {
namespace {

constexpr double kSkip = 0.2;         // s after the excitation's end: the cables' axial transient
constexpr double kPairWindow = 0.15;  // a measured frequency pairs with a model one within ±15 %

// The platform's natural frequencies on elastic cables (the plant model, linearised at its rest on
// the unstretched lengths `l0`: the slowest 6 − n oscillatory pairs, damped as measured), ascending;
// empty when the plant has no rest there.
std::vector<double> elastic_frequencies(const Robot& robot, const PlantSettings& settings, const VecN<double>& l0,
                                        const Vec6<double>& guess, int lambda) {
  Plant plant;
  if (plant.init(robot, settings, 1e-3, l0, guess)) return {};
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(plant.linearised(l0.data()), false);
  std::vector<double> f;
  for (int k = 0; k < eig.eigenvalues().size(); ++k)
    if (eig.eigenvalues()[k].imag() > 0.0) f.push_back(eig.eigenvalues()[k].imag() / (2.0 * kPi));
  std::sort(f.begin(), f.end());
  if (static_cast<int>(f.size()) < lambda) return {};
  f.resize(lambda);
  return f;
}

// Block means of `factor` samples: an anti-alias filter and a decimation in one (its first null at
// the new rate, far above the platform's modes).
OscillationRecord decimate(const OscillationRecord& in, int factor) {
  OscillationRecord out;
  out.names = in.names;
  const int blocks = in.samples() / factor;
  out.t.resize(blocks);
  out.y.resize(blocks, in.channels());
  for (int b = 0; b < blocks; ++b) {
    out.t[b] = 0.5 * (in.t[b * factor] + in.t[b * factor + factor - 1]);
    out.y.row(b) = in.y.middleRows(b * factor, factor).colwise().mean();
  }
  return out;
}

// One pose: the measured lengths (stretched), the model there, the pencil on the torque channels,
// the pairing; true with `row` filled when a frequency was found (else pr.problem says why).
bool analyse_pose(const Robot& robot, const CalibrationPlan& plan, const PoseRecord& r, const CalibrationSettings& s,
                  int row_number, PoseResult& pr, ExperimentRow& row) {
  pr.pose = r.pose;
  pr.lengths = r.lengths.colwise().mean().transpose();
  pr.torque_permille = r.torque.colwise().mean().transpose();
  pr.min_torque_permille = r.torque.size() ? r.torque.minCoeff() : 0.0;
  const CalibrationPose& cp = plan.poses[r.pose];
  EquilibriumAnalysis eq;
  const VecN<double> unstretched = pr.lengths;
  Status st = analyse_at_lengths(robot, pr.lengths, cp.pose, AnalysisOptions{}, eq);
  if (st == Status::kOk && s.ea > 0.0) {
    // The cables stretch under their tension by T l₀/EA (0.6 mm at 40 N over 1.5 m for EA = 1e5 N):
    // the rigid model's lengths are the stretched ones, or the offsets would absorb the stretch.
    for (int i = 0; i < robot.n; ++i) pr.lengths[i] *= 1.0 + eq.tensions[i] / s.ea;
    st = analyse_at_lengths(robot, pr.lengths, eq.pose, AnalysisOptions{}, eq);
  }
  if (st != Status::kOk || !eq.modal.stable) {
    pr.problem = "no stable equilibrium of the model at the measured lengths";
    return false;
  }
  const int lambda = eq.modal.lambda;
  const double f_lo = eq.modal.frequencies_hz.head(lambda).minCoeff(),
               f_hi = eq.modal.frequencies_hz.head(lambda).maxCoeff();
  OscillationRecord rec = torque_record(robot, r);
  const double rate = rec.sample_period() > 0 ? 1.0 / rec.sample_period() : 0.0;
  const int factor = std::max(1, static_cast<int>(std::floor(rate / std::max(50.0, 10.0 * f_hi))));
  if (factor > 1) rec = decimate(rec, factor);
  if (Error e = check_record(rec)) {
    pr.problem = "the torque record: " + e.message;
    return false;
  }
  PencilOptions po;
  po.max_modes = std::min(6, lambda + 2);
  po.min_frequency_hz = 0.5 * f_lo;
  po.max_frequency_hz = std::min(2.0 * f_hi, 0.45 / rec.sample_period());
  pr.estimate = estimate_pencil(rec, po);
  pr.f_measured.assign(lambda, 0.0);
  pr.f_raw.assign(lambda, 0.0);
  pr.f_sigma.assign(lambda, 0.0);
  pr.f_before.assign(lambda, 0.0);
  pr.elastic_ratio.assign(lambda, 1.0);
  for (int j = 0; j < lambda; ++j) pr.f_before[j] = eq.modal.frequencies_hz[j];
  if (s.ea > 0.0) {
    const std::vector<double> fe = elastic_frequencies(robot, s.plant, unstretched, eq.pose, lambda);
    if (fe.empty()) {
      pr.problem = "the plant model has no rest on elastic cables at the measured lengths";
      return false;
    }
    for (int j = 0; j < lambda; ++j) pr.elastic_ratio[j] = pr.f_before[j] / fe[j];
  }
  if (!pr.estimate.ok()) {
    pr.problem = "the pencil: " + pr.estimate.error;
    return false;
  }
  // Each model mode takes the nearest estimated frequency within the window, each used once.
  std::vector<bool> used(pr.estimate.modes.size(), false);
  for (int j = 0; j < lambda; ++j) {
    const double fm = pr.f_before[j] / pr.elastic_ratio[j];  // the model's, on elastic cables
    int best = -1;
    double gap = kPairWindow * fm;
    for (std::size_t k = 0; k < pr.estimate.modes.size(); ++k) {
      const double d = std::fabs(pr.estimate.modes[k].frequency_hz - fm);
      if (!used[k] && d <= gap) {
        gap = d;
        best = static_cast<int>(k);
      }
    }
    if (best < 0) continue;
    used[best] = true;
    pr.f_raw[j] = pr.estimate.modes[best].frequency_hz;
    pr.f_measured[j] = pr.f_raw[j] * pr.elastic_ratio[j];
    pr.f_sigma[j] = pr.estimate.modes[best].uncertainty_hz * pr.elastic_ratio[j];
  }
  row.row = row_number;
  row.exp = r.pose + 1;
  row.n_cables = robot.n;
  for (int i = 0; i < robot.n; ++i) row.cables[i] = i;
  row.lengths = pr.lengths;
  for (int j = 0; j < lambda; ++j)
    if (pr.f_measured[j] > 0.0) {
      row.f_exp.push_back(pr.f_measured[j]);
      row.mode.push_back(j);
    }
  row.has_guess = true;
  row.pose = eq.pose;
  const bool torque_known =
      static_cast<int>(s.rated_torques.size()) == robot.n &&
      std::all_of(s.rated_torques.begin(), s.rated_torques.end(), [](double v) { return v > 0.0; });
  if (torque_known) {
    row.has_tensions = true;
    row.tensions.resize(robot.n);
    for (int i = 0; i < robot.n; ++i) {
      const WinchParams& w = robot.cables[i].winch;
      row.tensions[i] = pr.torque_permille[i] * 1e-3 * s.rated_torques[i] * w.gear_ratio / w.drum_radius;
    }
  }
  if (row.f_exp.empty()) pr.problem = "no frequency of the pencil's is within 15 % of a model frequency";
  return pr.problem.empty();
}

}  // namespace

OscillationRecord torque_record(const Robot& robot, const PoseRecord& r) {
  OscillationRecord rec;
  for (int i = 0; i < robot.n; ++i) rec.names.push_back(std::string("torque_") + robot.cables[i].name);
  int first = 0;
  while (first < static_cast<int>(r.t.size()) && r.t[first] - r.t.front() < kSkip) ++first;
  const int n = static_cast<int>(r.t.size()) - first;
  rec.t.resize(std::max(0, n));
  rec.y = r.torque.bottomRows(std::max(0, n));
  for (int k = 0; k < n; ++k) rec.t[k] = r.t[first + k] - r.t[first];
  return rec;
}

Error analyse_calibration(const Robot& robot, const CalibrationPlan& plan, const std::vector<PoseRecord>& records,
                          const CalibrationSettings& s, CalibrationResult& out) {
  out = CalibrationResult{};
  for (const PoseRecord& r : records) {
    PoseResult pr;
    ExperimentRow row;
    if (analyse_pose(robot, plan, r, s, static_cast<int>(out.rows.size()) + 1, pr, row)) {
      out.rows.push_back(row);
    }
    out.poses.push_back(std::move(pr));
  }
  if (out.rows.empty()) return make_error(Status::kInvalidArgument, "calibration: no pose gave a frequency");
  out.ident_error = identify(robot, out.rows, s.ident, out.ident);
  if (out.ident_error && out.ident_error.status != Status::kNoConvergence) return Error::ok();
  // The model frequencies after, at the same measured lengths (with the identified offsets).
  std::size_t k = 0;
  for (PoseResult& pr : out.poses) {
    if (!pr.problem.empty()) continue;
    const ExperimentRow& row = out.rows[k++];
    pr.f_after.assign(pr.f_before.size(), 0.0);
    const std::vector<double> after = predict_row(out.ident.robot, out.ident.offsets, row);
    for (std::size_t m = 0; m < row.mode.size() && m < after.size(); ++m) pr.f_after[row.mode[m]] = after[m];
  }
  return Error::ok();
}

std::string rows_json(const Robot& robot, const std::vector<ExperimentRow>& rows,
                      const std::vector<std::vector<double>>& f_model, const std::string& lengths_map) {
  nlohmann::json doc;
  doc["lengths_map"] = lengths_map;
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const ExperimentRow& row = rows[k];
    nlohmann::json r;
    r["exp"] = row.exp;
    nlohmann::json cables = nlohmann::json::array(), l = nlohmann::json::array();
    for (int c = 0; c < row.n_cables; ++c) {
      cables.push_back(robot.cables[row.cables[c]].name);
      l.push_back(row.lengths[c]);
    }
    r["cables"] = cables;
    r["l"] = l;
    const std::vector<double>& fm = f_model[k];
    std::vector<double> fe(fm.size(), 0.0);
    for (std::size_t m = 0; m < row.mode.size(); ++m) fe[row.mode[m]] = row.f_exp[m];
    r["f_exp"] = fe;
    r["f_model"] = fm;
    r["pose"] = std::vector<double>(row.pose.data(), row.pose.data() + 6);
    out.push_back(r);
  }
  doc["rows"] = out;
  return doc.dump(2) + "\n";
}

}  // namespace cdpr::host
