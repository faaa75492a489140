#include "cdpr/host/estimation/oscillation_campaign.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <fmt/format.h>

#include "cdpr/kinematics/coordinate_split.hpp"
#include "cdpr/host/estimation/fft_estimator.hpp"
#include "cdpr/host/estimation/mode_pairing.hpp"
#include "cdpr/host/estimation/pencil_estimator.hpp"

namespace cdpr::host {
namespace {

Eigen::MatrixXcd estimated_shapes(const FrequencyEstimate& e, int channels) {
  Eigen::MatrixXcd m(channels, static_cast<Eigen::Index>(e.modes.size()));
  for (std::size_t k = 0; k < e.modes.size(); ++k)
    for (int c = 0; c < channels; ++c) m(c, k) = e.modes[k].complex_shape[c];
  return m;
}

double min_gap(const EquilibriumAnalysis& a) {
  double g = std::numeric_limits<double>::infinity();
  for (int j = 1; j < a.modal.lambda; ++j) g = std::min(g, a.modal.frequencies_hz[j] - a.modal.frequencies_hz[j - 1]);
  return g;
}

}  // namespace

double relative_error_pct(const CampaignCase& c, int j, bool pencil) {
  const std::vector<int>& pair = pencil ? c.pencil_pair : c.fft_pair;
  const FrequencyEstimate& e = pencil ? c.pencil : c.fft;
  if (j >= static_cast<int>(pair.size()) || pair[j] < 0) return std::numeric_limits<double>::quiet_NaN();
  const double f = c.experiment.model.modal.frequencies_hz[j];
  return 100.0 * (e.modes[pair[j]].frequency_hz - f) / f;
}

namespace {

using Chosen = std::vector<std::pair<Vec6<double>, EquilibriumAnalysis>>;

// Equilibria spread over the workspace: the pulleys' horizontal box shrunk by a fifth on each side,
// heights from 0.3 to 1.3 times half its larger side below the lowest pulley (the prototype's
// experiments spread so), stable, taut; with one case of two close modes put last when the
// workspace has one. `close` is its index (−1: none).
Error choose_equilibria(const Robot& robot, const CoordinateSplit& split, const CampaignSettings& s, Chosen& chosen,
                        int& close, int& attempts) {
  Vec3<double> lo = robot.cables[0].d, hi = robot.cables[0].d;
  for (int i = 1; i < robot.n; ++i) {
    lo = lo.cwiseMin(robot.cables[i].d);
    hi = hi.cwiseMax(robot.cables[i].d);
  }
  const Vec3<double> shrink = 0.2 * (hi - lo);
  const double half = 0.5 * std::max(hi.x() - lo.x(), hi.y() - lo.y());
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto candidate = [&](Vec6<double>& target, EquilibriumAnalysis& a) {
    ++attempts;
    target.setZero();
    target[0] = lo.x() + shrink.x() + u(rng) * (hi.x() - lo.x() - 2 * shrink.x());
    target[1] = lo.y() + shrink.y() + u(rng) * (hi.y() - lo.y() - 2 * shrink.y());
    target[2] = lo.z() - half * (0.3 + u(rng));
    for (int k = 3; k < 6; ++k) target[k] = (u(rng) - 0.5) * 0.2;  // only the controlled angles count
    AnalysisOptions options;
    if (analyse_at_controlled(robot, split, target, options, a) != Status::kOk) return false;
    return a.modal.stable && a.tensions.head(robot.n).minCoeff() >= s.min_tension && a.modal.frequencies_hz[0] > 0.1;
  };
  const int max_attempts = 50 * s.equilibria + 400;
  while (static_cast<int>(chosen.size()) < s.equilibria && attempts < max_attempts) {
    Vec6<double> target;
    EquilibriumAnalysis a;
    if (candidate(target, a)) chosen.emplace_back(target, a);
  }
  if (static_cast<int>(chosen.size()) < s.equilibria)
    return make_error(Status::kNoConvergence,
                      fmt::format("campaign: only {} stable equilibria with every cable above {:.3g} N in {} attempts",
                                  chosen.size(), s.min_tension, attempts));
  close = -1;
  if (s.close_pair_hz > 0.0 && robot.n < 5) {
    for (std::size_t k = 0; k < chosen.size(); ++k)
      if (min_gap(chosen[k].second) < s.close_pair_hz) close = static_cast<int>(k);
    // None by chance: look for one (bounded), and put it last.
    for (int tries = 0; close < 0 && tries < 400; ++tries) {
      Vec6<double> target;
      EquilibriumAnalysis a;
      if (candidate(target, a) && min_gap(a) < s.close_pair_hz) {
        chosen.back() = {target, a};
        close = static_cast<int>(chosen.size()) - 1;
      }
    }
  }
  return Error::ok();
}

// Case k: the free oscillation at its lengths, both estimators, their modes paired with the model's.
Error run_case(const Robot& robot, const CampaignSettings& s, const Chosen& chosen, std::size_t k, int close,
               CampaignCase& c) {
  c.target = chosen[k].first;
  c.lengths = chosen[k].second.lengths;
  c.min_gap_hz = min_gap(chosen[k].second);
  c.close_pair = static_cast<int>(k) == close;
  FreeOscillationSettings es = s.experiment;
  es.seed = s.seed * 1000003ULL + k;
  Result<FreeOscillationExperiment> x = run_free_oscillation(robot, c.lengths, chosen[k].second.pose, es);
  if (!x) return make_error(x.error().status, fmt::format("campaign equilibrium {}: {}", k + 1, x.error().message));
  c.experiment = std::move(x).value();
  const int lambda = c.experiment.model.modal.lambda;
  PencilOptions po;
  po.max_modes = lambda + 2;  // room for what the model does not have
  FftOptions fo;
  fo.max_modes = lambda + 2;
  c.pencil = estimate_pencil(c.experiment.record, po);
  c.fft = estimate_fft(c.experiment.record, fo);
  const int channels = c.experiment.record.channels();
  c.pencil_pair.assign(lambda, -1);
  c.fft_pair.assign(lambda, -1);
  if (c.pencil.ok())
    c.pencil_pair =
        pair_by_mac(c.experiment.model_shapes, estimated_shapes(c.pencil, channels), s.min_mac, &c.pencil_mac);
  if (c.fft.ok())
    c.fft_pair = pair_by_mac(c.experiment.model_shapes, estimated_shapes(c.fft, channels), s.min_mac, &c.fft_mac);
  return Error::ok();
}

// Mode j's statistics over the cases (Tables 3 and 4): found, mean and max |Δf| %, mean σ %.
ModeStatistics mode_statistics(const std::vector<CampaignCase>& cases, int j) {
  ModeStatistics m;
  m.mode = j + 1;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const CampaignCase& c = cases[k];
    const double f = c.experiment.model.modal.frequencies_hz[j];
    const double ep = std::fabs(relative_error_pct(c, j, true)), ef = std::fabs(relative_error_pct(c, j, false));
    if (std::isfinite(ep)) {
      ++m.found_pencil;
      m.mean_pencil += ep;
      m.mean_sigma_pencil += 100.0 * c.pencil.modes[c.pencil_pair[j]].uncertainty_hz / f;
      if (ep > m.max_pencil) {
        m.max_pencil = ep;
        m.max_pencil_case = static_cast<int>(k) + 1;
      }
    }
    if (std::isfinite(ef)) {
      ++m.found_fft;
      m.mean_fft += ef;
      m.mean_sigma_fft += 100.0 * c.fft.modes[c.fft_pair[j]].uncertainty_hz / f;
      if (ef > m.max_fft) {
        m.max_fft = ef;
        m.max_fft_case = static_cast<int>(k) + 1;
      }
    }
  }
  if (m.found_pencil) {
    m.mean_pencil /= m.found_pencil;
    m.mean_sigma_pencil /= m.found_pencil;
  }
  if (m.found_fft) {
    m.mean_fft /= m.found_fft;
    m.mean_sigma_fft /= m.found_fft;
  }
  return m;
}

}  // namespace

Result<CampaignResult> run_campaign(const Robot& robot, const CampaignSettings& s) {
  CampaignResult out;
  if (s.equilibria < 1 || s.equilibria > 1000 || !(s.min_tension >= 0.0))
    return make_error(Status::kInvalidArgument, "campaign: 1 to 1000 equilibria, min_tension >= 0");
  CoordinateSplit split;
  if (default_controlled_split(robot.n, split) != Status::kOk)
    return make_error(Status::kInvalidRobot, "campaign: no controlled coordinates for this number of cables");
  Chosen chosen;
  int close = -1;
  if (Error e = choose_equilibria(robot, split, s, chosen, close, out.attempts)) return e;
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    CampaignCase c;
    if (Error e = run_case(robot, s, chosen, k, close, c)) return e;
    out.cases.push_back(std::move(c));
  }
  const int lambda = robot.free_count();
  for (int j = 0; j < lambda; ++j) out.modes.push_back(mode_statistics(out.cases, j));
  return out;
}

}  // namespace cdpr::host
