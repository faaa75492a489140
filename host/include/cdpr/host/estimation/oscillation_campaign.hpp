// The paper's Section V campaign on the simulated robot: equilibria spread over the workspace, a
// free-oscillation experiment at each, both estimators on every record, modes paired with the
// model's by MAC, and the statistics of Tables 3 and 4 per mode (the analogue for one architecture).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/host/estimation/free_oscillation.hpp"
#include "cdpr/host/estimation/frequency_estimate.hpp"

namespace cdpr::host {

struct CampaignSettings {
  int equilibria = 30;
  std::uint64_t seed = 1;
  FreeOscillationSettings experiment;  // its seed is replaced by one per equilibrium
  double min_tension = 2.0;            // N: equilibria with a cable below this are skipped
  // Make one equilibrium a case of two modes closer than this (Hz), when the workspace has one.
  double close_pair_hz = 0.1;
  double min_mac = 0.5;  // pairing threshold
};

struct CampaignCase {
  Vec6<double> target = Vec6<double>::Zero();  // the controlled coordinates asked for
  VecN<double> lengths;
  FreeOscillationExperiment experiment;
  FrequencyEstimate pencil, fft;
  std::vector<int> pencil_pair, fft_pair;  // per model mode: the estimated mode, or −1
  std::vector<double> pencil_mac, fft_mac;
  double min_gap_hz = 0.0;  // the model's closest pair of frequencies
  bool close_pair = false;  // chosen as the close-modes case
};

struct ModeStatistics {
  int mode = 0;  // j, from 1
  int found_pencil = 0, found_fft = 0;
  double mean_pencil = 0, max_pencil = 0, mean_fft = 0, max_fft = 0;  // |Δf| %, eq. (60)
  int max_pencil_case = -1, max_fft_case = -1;                        // from 1
  double mean_sigma_pencil = 0, mean_sigma_fft = 0;                   // σ %, (59) for the fft
};

struct CampaignResult {
  std::vector<CampaignCase> cases;
  std::vector<ModeStatistics> modes;
  int attempts = 0;  // equilibria tried
};

// kInvalidArgument for bad settings; kNoConvergence when the workspace does not hold enough stable,
// taut equilibria within the bounded number of attempts; a case's experiment's status otherwise.
Result<CampaignResult> run_campaign(const Robot& robot, const CampaignSettings& settings);

// Per-case relative error (%) of a paired estimate, NaN when the mode was not found.
double relative_error_pct(const CampaignCase& c, int mode, bool pencil);

}  // namespace cdpr::host
