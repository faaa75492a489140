// A record of several hand pushes read as a lab needs it: cut into its free decays (each push and
// its release found, the contact time left out), every decay estimated on its own (the pencil), the
// modes matched across decays, and per mode the frequency at small amplitude with an uncertainty
// that covers the scatter between decays.
//   - The hand holds the platform displaced: the record averaged over three boxes of `window` (about
//     the longest period) sits at the rest while the platform swings freely (a swing at f ≥ 1/window
//     leaks into it at most sinc³ ≈ 1 % of its amplitude) and away from it while the hand holds it.
//     The rest is that average's running median over ±4 windows (a wide swing's mean is not the rest). Contact: the
//     average's offset from rest above offset_ratio × the oscillation's amplitude and 5 % of the largest offset, left
//     below half of both. The release: where the offset falls through half its peak (on the simulated pushes, 0.8 s
//     rise and 0.3 s hold, 0.30-0.31 s after the hand let go, never before). A decay runs from a
//     quarter window after a release to a window's half before the next contact. No contact found:
//     the whole record is one decay (a single release, as `cdpr experiment` records).
//   - A decay's fit that does not converge, whose residual is above 3× the decays' median (the
//     free-decay model does not explain it: a push the offset missed), a mode with a negative damping ratio (beyond 2σ)
//     or no finite σ is not used, the reason kept (FreeDecay::refused, ::dropped); nothing usable at all is
//     kNoConvergence with the reasons. A mode counts when it is found in at least half of the usable
//     decays (and in two); with `modes` given (the robot's free coordinates) the `modes` found most
//     often are kept and a shortfall is said.
//   - Per mode and decay: f ± σ and the rms amplitude A over the decay (from the fit's start
//     amplitude and damping). The small-amplitude frequency is f₀ of the coupled backbone
//     f = f₀ + Σ_j b_j A_j² (every mode's amplitude in that decay: a pendulum's frequency falls with
//     its own swing and the others'), weighted by 1/σ², over the decays with every mode (at least
//     modes + 2 of them); else of f = f₀ + b·A² (at least 3 decays); else the weighted mean, said to be
//     the frequency at the decays' amplitude. σ scaled by the fit's Birge ratio √(χ²/dof) when the
//     decays disagree beyond their σ.
#pragma once

#include <string>
#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/host/estimation/frequency_estimate.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"
#include "cdpr/host/estimation/pencil_estimator.hpp"

namespace cdpr::host {

struct DecayOptions {
  double window = 1.0;         // s: about the longest period in the record
  double min_decay = 2.0;      // s: shorter free stretches are not used
  double offset_ratio = 0.08;  // contact: the averaged offset above this × the oscillation's amplitude
  int modes = 0;               // the robot's free coordinates (0: as many as the decays agree on)
  double match = 0.05;         // modes of two decays match within this relative frequency (and MAC ≥ 0.8)
  PencilOptions pencil;        // per decay (max_modes raised to modes + 2 when `modes` is given)
};

struct FreeDecay {
  double start = 0.0, end = 0.0;  // s, the stretch estimated
  double release = -1.0;          // s, the release found before it (−1: the record began free)
  FrequencyEstimate estimate;
  std::string refused;               // why this decay gives nothing ("" when used)
  std::vector<std::string> dropped;  // its modes not used, each with the reason (negative damping, no σ)
};

struct DecayMode {
  double frequency_hz = 0.0;                         // at small amplitude
  double sigma_hz = 0.0;                             // covers the scatter between decays
  bool backbone = false;                             // f₀ of the backbone fit (false: the mean)
  double slope = 0.0, slope_sigma = 0.0;             // b of its own amplitude (Hz per unit²) and its σ
  double birge = 1.0;                                // √(χ²/(n−1)), 1 for one decay
  std::vector<int> decay;                            // per decay used: its index in DecayAnalysis::decays
  std::vector<double> f, sigma, amplitude, damping;  // per decay used (amplitude: rms over the decay)
  std::vector<double> shape;                         // of the decay with the largest amplitude
  std::string note;                                  // one decay only, too few decays, ...
};

struct DecayAnalysis {
  std::vector<FreeDecay> decays;
  std::vector<DecayMode> modes;  // ascending frequency
  std::vector<std::string> notes;
  int contacts = 0;  // pushes found
  struct Push {
    double start = 0.0, release = 0.0;  // s: the hand's contact found, and its letting go
  };
  std::vector<Push> pushes;
};

// kInvalidArgument for a bad record or options; kNoConvergence, with the reasons, when no decay gives
// a mode.
Result<DecayAnalysis> analyse_free_decays(const OscillationRecord& record, const DecayOptions& options = {});

}  // namespace cdpr::host
