// A hand-excited free-motion experiment on the simulated robot, as a lab runs one: the winches hold
// their lengths, a hand pushes the platform (a force at a point of the platform that rises over the
// contact, is held, and lets go), the platform swings freely until the next push; several pushes in
// one record, the markers recorded throughout. Beside the record: when the hand was on the platform
// (the truth the decay finder is checked against) and the plant's own linearised frequencies at its
// rest (the truth the small-amplitude frequencies are checked against).
#pragma once

#include <vector>

#include "cdpr/host/error.hpp"
#include "cdpr/host/estimation/free_oscillation.hpp"

namespace cdpr::host {

struct PushSettings {
  int pushes = 6;
  double lead = 1.0;           // s at rest before the first push
  double rise = 0.8;           // s: the force rises (half cosine)
  double hold = 0.3;           // s: held at its peak
  double release = 0.02;       // s: the force falls to zero (a hand letting go)
  double free = 6.0;           // s: free between a release and the next push
  double displacement = 3e-3;  // m: about the largest marker displacement a push gives
};

struct PushedOscillationExperiment {
  EquilibriumAnalysis model;                       // the rigid model at the lengths
  OscillationRecord record;                        // t, m1_x, m1_y, m1_z, …
  std::vector<double> contact_start, contact_end;  // s, per push: the hand on the platform
  std::vector<double> plant_hz;  // the plant's linearised frequencies at rest, the rigid model's count, ascending
  double min_tension = 0.0;      // N, over the record
  int slack_events = 0;
};

// `record` gives the rate, noise, markers, plant and seed (its duration and displacement are unused).
// kInvalidArgument for bad settings; the model's or the plant's status otherwise.
Result<PushedOscillationExperiment> run_pushed_oscillation(const Robot& robot, const VecN<double>& lengths,
                                                           const Vec6<double>& guess,
                                                           const FreeOscillationSettings& record,
                                                           const PushSettings& push);

}  // namespace cdpr::host
