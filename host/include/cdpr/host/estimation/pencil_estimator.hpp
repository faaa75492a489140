// Frequencies, damping ratios, amplitudes and mode shapes from a multi-channel record: the matrix
// pencil (Hua & Sarkar) on the channels' stacked Hankel matrices gives the poles z = e^{(−a+iω)Δt}
// shared by every channel, linear least squares gives each channel's complex amplitudes (the mode
// shapes), and a nonlinear least-squares fit of damped sinusoids (Ceres, damped_sinusoid_fit.hpp),
// weighted by each channel's residual noise, refines all of them to the maximum-likelihood estimate;
// its covariance (ceres::Covariance, scaled by the reduced χ²) gives the uncertainties. The pencil
// separates modes closer than the FFT's 1/T when the noise allows; the fit comes near the
// Cramér–Rao bound.
#pragma once

#include "cdpr/host/estimation/frequency_estimate.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"

namespace cdpr::host {

struct PencilOptions {
  int max_modes = 6;              // at most this many oscillatory modes
  int max_pencil = 250;           // the pencil parameter L ≤ this (and ≤ samples/3): the subspace's size
  double min_frequency_hz = 0.0;  // ignore poles at or below (0: one cycle over the record)
  double max_frequency_hz = 0.0;  // and at or above (0: 0.45 × the sampling rate)
  double order_threshold = 2.0;   // a singular value counts as signal above this × the noise floor
  bool refine = true;             // the Ceres fit (false: the pencil and linear amplitudes alone)
  int max_iterations = 100;
};

FrequencyEstimate estimate_pencil(const OscillationRecord& record, const PencilOptions& options = {});

}  // namespace cdpr::host
