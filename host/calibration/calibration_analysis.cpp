#include "cdpr/host/calibration/calibration_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/calibration/mode_tensions.hpp"
#include "cdpr/host/estimation/mode_pairing.hpp"
#include "cdpr/host/estimation/pencil_estimator.hpp"
#include "cdpr/host/sim/plant.hpp"

namespace cdpr::host {
namespace {

constexpr double kSkip = 0.2;         // s after the excitation's end: the cables' axial transient
constexpr double kPairWindow = 0.15;  // a measured frequency pairs with a model one within ±15 %
constexpr double kMinMac = 0.5;       // and its shape in the tensions with the model's: MAC at least this
constexpr int kPairingRounds = 3;     // fits with the pairing renewed by the robot identified
constexpr double kNotFound = std::numeric_limits<double>::quiet_NaN();  // a mode the pencil did not find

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

// Pairs the pencil's modes with the model's (pr.f_model / pr.elastic_ratio: the model's frequencies
// on elastic cables) by their shapes in the cable tensions: MAC of the model's tension change per mode
// (mode_tensions.hpp) with the pencil's complex amplitudes on the torque channels, each channel through
// its drive to a tension. A pair needs MAC ≥ kMinMac and a frequency within ±kPairWindow; among those the
// assignment with the largest summed MAC wins (pair_by_score), so two modes whose order crosses between
// model and robot still pair right. A model mode left unpaired is named in pr.missing.
void pair_modes(const Robot& robot, const CalibrationSettings& s, const Eigen::MatrixXd& model_shapes, PoseResult& pr) {
  const int lambda = static_cast<int>(model_shapes.cols()), K = static_cast<int>(pr.estimate.modes.size());
  const bool rated = static_cast<int>(s.rated_torques.size()) == robot.n;
  Eigen::MatrixXd score = Eigen::MatrixXd::Constant(lambda, K, -1.0), macs = Eigen::MatrixXd::Zero(lambda, K);
  for (int k = 0; k < K; ++k) {
    const EstimatedMode& m = pr.estimate.modes[k];
    Eigen::VectorXcd measured(robot.n);
    for (int i = 0; i < robot.n; ++i) {
      // ‰ of the rated torque to N at the cable (a common factor where 0x6076 is unknown).
      const WinchParams& w = robot.cables[i].winch;
      const double torque = rated && s.rated_torques[i] > 0.0 ? 1e-3 * s.rated_torques[i] : 1.0;
      measured[i] = m.complex_shape[i] * (torque * w.gear_ratio / w.drum_radius);
    }
    for (int j = 0; j < lambda; ++j) {
      macs(j, k) = mac(model_shapes.col(j).cast<std::complex<double>>(), measured);
      const double fm = pr.f_model[j] / pr.elastic_ratio[j];
      if (std::fabs(m.frequency_hz - fm) <= kPairWindow * fm && macs(j, k) >= kMinMac) score(j, k) = macs(j, k);
    }
  }
  const std::vector<int> pair = pair_by_score(score, kMinMac);
  pr.missing.clear();
  pr.pencil_mode.assign(lambda, -1);
  for (int j = 0; j < lambda; ++j) {
    const int k = pair[j];
    if (k < 0) {
      // Why: the nearest pencil mode in frequency, and how its shape compares.
      int near = -1;
      const double fm = pr.f_model[j] / pr.elastic_ratio[j];
      for (int q = 0; q < K; ++q)
        if (near < 0 ||
            std::fabs(pr.estimate.modes[q].frequency_hz - fm) < std::fabs(pr.estimate.modes[near].frequency_hz - fm))
          near = q;
      pr.missing +=
          fmt::format("{}mode {} ({:.3f} Hz in the model) not found", pr.missing.empty() ? "" : "; ", j + 1, fm);
      if (near >= 0)
        pr.missing += fmt::format(": the nearest of the pencil's {} is {:.3f} Hz with MAC {:.2f}", K,
                                  pr.estimate.modes[near].frequency_hz, macs(j, near));
      continue;
    }
    pr.mac[j] = macs(j, k);
    pr.pencil_mode[j] = k;
    pr.f_raw[j] = pr.estimate.modes[k].frequency_hz;
    pr.f_measured[j] = pr.f_raw[j] * pr.elastic_ratio[j];
    pr.f_sigma[j] = pr.estimate.modes[k].uncertainty_hz * pr.elastic_ratio[j];
  }
}

// One pose's measurements: the drives' mean lengths (stretched by the model's tensions there) and
// torques, and the pencil on the torque channels in the band of the model's frequencies; false with
// pr.problem saying why when the pose can give no row.
bool measure_pose(const Robot& robot, const CalibrationPlan& plan, const PoseRecord& r, const CalibrationSettings& s,
                  PoseResult& pr) {
  pr.pose = r.pose;
  pr.lengths = r.lengths.colwise().mean().transpose();
  pr.unstretched = pr.lengths;
  pr.torque_permille = r.torque.colwise().mean().transpose();
  pr.min_torque_permille = r.torque.size() ? r.torque.minCoeff() : 0.0;
  const CalibrationPose& cp = plan.poses[r.pose];
  EquilibriumAnalysis eq;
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
  pr.guess = eq.pose;
  pr.f_before.assign(eq.modal.frequencies_hz.data(), eq.modal.frequencies_hz.data() + lambda);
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
  if (!pr.estimate.ok()) {
    pr.problem = "the pencil: " + pr.estimate.error;
    return false;
  }
  return true;
}

// A measured pose against `model` (the robot calibrated, or the one identified with its `offsets`
// added to the measured lengths): its equilibrium and modes there, each measured mode paired with one
// of them (pair_modes), and the row the fit takes. False with pr.problem when no mode pairs.
bool pair_pose(const Robot& model, const std::vector<double>& offsets, const CalibrationSettings& s, int row_number,
               PoseResult& pr, ExperimentRow& row) {
  VecN<double> lengths = pr.lengths, unstretched = pr.unstretched;
  for (int i = 0; i < model.n && !offsets.empty(); ++i) {
    lengths[i] += offsets[i];
    unstretched[i] += offsets[i];
  }
  EquilibriumAnalysis eq;
  if (analyse_at_lengths(model, lengths, pr.guess, AnalysisOptions{}, eq) != Status::kOk || !eq.modal.stable) {
    pr.problem = "no stable equilibrium of the model at the measured lengths";
    return false;
  }
  const int lambda = eq.modal.lambda;
  pr.f_measured.assign(lambda, kNotFound);
  pr.f_raw.assign(lambda, kNotFound);
  pr.f_sigma.assign(lambda, kNotFound);
  pr.mac.assign(lambda, kNotFound);
  pr.f_model.assign(eq.modal.frequencies_hz.data(), eq.modal.frequencies_hz.data() + lambda);
  pr.elastic_ratio.assign(lambda, 1.0);
  if (s.ea > 0.0) {
    const std::vector<double> fe = elastic_frequencies(model, s.plant, unstretched, eq.pose, lambda);
    if (fe.empty()) {
      pr.problem = "the plant model has no rest on elastic cables at the measured lengths";
      return false;
    }
    for (int j = 0; j < lambda; ++j) pr.elastic_ratio[j] = pr.f_model[j] / fe[j];
  }
  Eigen::MatrixXd model_shapes;
  if (mode_tension_shapes(model, eq, model_shapes) != Status::kOk) {
    pr.problem = "the model's mode shapes at the measured lengths";
    return false;
  }
  pair_modes(model, s, model_shapes, pr);
  row = ExperimentRow{};
  row.row = row_number;
  row.exp = pr.pose + 1;
  row.n_cables = model.n;
  for (int i = 0; i < model.n; ++i) row.cables[i] = i;
  row.lengths = pr.lengths;  // through --robot's encoder zeros: the fit adds its offsets
  for (int j = 0; j < lambda; ++j)
    if (std::isfinite(pr.f_measured[j])) {
      row.f_exp.push_back(pr.f_measured[j]);
      row.mode.push_back(j);
    }
  row.has_guess = true;
  row.pose = eq.pose;
  const bool torque_known =
      static_cast<int>(s.rated_torques.size()) == model.n &&
      std::all_of(s.rated_torques.begin(), s.rated_torques.end(), [](double v) { return v > 0.0; });
  if (torque_known) {
    row.has_tensions = true;
    row.tensions.resize(model.n);
    for (int i = 0; i < model.n; ++i) {
      const WinchParams& w = model.cables[i].winch;
      row.tensions[i] = pr.torque_permille[i] * 1e-3 * s.rated_torques[i] * w.gear_ratio / w.drum_radius;
    }
  }
  pr.problem = row.f_exp.empty() ? "no mode of the pencil's matches a model mode (" + pr.missing + ")" : "";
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

namespace {

// Every measured pose paired against `model` (and `offsets`): the rows, in the order of the poses.
std::vector<ExperimentRow> pair_all(const Robot& model, const std::vector<double>& offsets,
                                    const CalibrationSettings& s, std::vector<PoseResult>& poses) {
  std::vector<ExperimentRow> rows;
  for (PoseResult& pr : poses) {
    if (!pr.measured) continue;
    ExperimentRow row;
    if (pair_pose(model, offsets, s, static_cast<int>(rows.size()) + 1, pr, row)) rows.push_back(row);
  }
  return rows;
}

std::vector<std::vector<int>> pairings(const std::vector<PoseResult>& poses) {
  std::vector<std::vector<int>> p;
  for (const PoseResult& pr : poses) p.push_back(pr.pencil_mode);
  return p;
}

}  // namespace

Error analyse_calibration(const Robot& robot, const CalibrationPlan& plan, const std::vector<PoseRecord>& records,
                          const CalibrationSettings& s, CalibrationResult& out) {
  out = CalibrationResult{};
  for (const PoseRecord& r : records) {
    PoseResult pr;
    pr.measured = measure_pose(robot, plan, r, s, pr);
    out.poses.push_back(std::move(pr));
  }
  out.rows = pair_all(robot, {}, s, out.poses);
  if (out.rows.empty()) return make_error(Status::kInvalidArgument, "calibration: no pose gave a frequency");
  out.ident_error = identify(robot, out.rows, s.ident, out.ident);
  // Paired again with the robot identified, whose modes are nearer the measured ones (two modes
  // close in frequency mix differently in the robot and the robot file, and their shapes with them):
  // refitted while a pairing changes, at most kPairingRounds times.
  for (out.pairing_rounds = 1; out.pairing_rounds < kPairingRounds && !out.ident_error; ++out.pairing_rounds) {
    const std::vector<std::vector<int>> before = pairings(out.poses);
    std::vector<ExperimentRow> rows = pair_all(out.ident.robot, out.ident.offsets, s, out.poses);
    if (pairings(out.poses) == before || rows.empty()) break;
    out.rows = std::move(rows);
    out.ident_error = identify(robot, out.rows, s.ident, out.ident);
  }
  if (out.ident_error && out.ident_error.status != Status::kNoConvergence) return Error::ok();
  // The model frequencies after, at the same measured lengths (with the identified offsets).
  std::size_t k = 0;
  for (PoseResult& pr : out.poses) {
    if (!pr.problem.empty()) continue;
    const ExperimentRow& row = out.rows[k++];
    pr.f_after.assign(pr.f_before.size(), kNotFound);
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
