// The paper's frequency identification (Section V, eq. 56-59), as printed: each channel filtered by a
// zero-phase FIR low-pass (stop band 10 Hz), its mean removed (eq. 56), zero-padded to 10 times its
// length (0.01 Hz bins for 10 s) and transformed; the peaks of every channel's amplitude spectrum that
// belong to one mode are averaged with their amplitudes as weights (eq. 58) and their weighted spread
// is the uncertainty (eq. 59). The grouping of peaks into modes, done by eye in the paper, is automatic
// here: peaks above `peak_threshold` of their channel's largest, grouped across channels when they lie
// within one native bin (1/T) of each other. Its limit is the native resolution 1/T: two modes closer
// than that make one peak.
#pragma once

#include "cdpr/host/estimation/frequency_estimate.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"

namespace cdpr::host {

struct FftOptions {
  int max_modes = 6;
  double stop_band_hz = 10.0;     // the low-pass filter's stop band (the paper's 10 Hz)
  double padding = 10.0;          // total length / record length (the paper's 10 n_s)
  double peak_threshold = 0.2;    // a peak counts above this fraction of its channel's largest peak
  double min_frequency_hz = 0.0;  // ignore peaks at or below this (0: two native bins)
};

FrequencyEstimate estimate_fft(const OscillationRecord& record, const FftOptions& options = {});

// The zero-phase low-pass filter alone (forward and backward through a Hamming-windowed sinc with
// its cut-off at 3/4 of the stop band), on one channel sampled at `rate` Hz.
Eigen::VectorXd zero_phase_lowpass(const Eigen::VectorXd& x, double rate, double stop_band_hz);

}  // namespace cdpr::host
