// What a frequency estimator finds in an oscillation record: modes with frequency, damping ratio,
// amplitude and shape, each with its uncertainty (1σ).
#pragma once

#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "cdpr/status.hpp"

namespace cdpr::host {

struct EstimatedMode {
  double frequency_hz = 0.0;
  double uncertainty_hz = 0.0;  // 1σ: the fit's covariance (pencil) or the peaks' spread, eq. 59 (fft)
  // Damping ratio ζ of e^{−ζω t}; NaN when the method does not estimate it (fft).
  double damping = std::numeric_limits<double>::quiet_NaN();
  double damping_sigma = std::numeric_limits<double>::quiet_NaN();
  double amplitude = 0.0;  // the largest channel amplitude at the record's start (channel units)
  // Per channel: the complex amplitude c with y_c(t) ∋ Re(c e^{(−σ + iω) t}) (pencil) or the FFT value
  // at the peak scaled to an amplitude (fft). Its real projection at the dominant phase is `shape`.
  std::vector<std::complex<double>> complex_shape;
  std::vector<double> shape;  // real, signed, largest |entry| = 1
  int peaks = 0;              // fft: the channel peaks averaged (eq. 58)
};

struct FrequencyEstimate {
  Status status = Status::kOk;
  std::string error;                 // what went wrong, naming the row or the channel
  std::string method;                // "pencil" or "fft"
  std::vector<EstimatedMode> modes;  // ascending frequency
  double noise_rms = 0.0;            // pencil: the fit residual's rms over all channels
  int iterations = 0;                // pencil: the Ceres refinement's iterations
  std::string termination;           // pencil: Ceres' termination type
  bool ok() const { return status == Status::kOk; }
};

// The shape's real projection: rotated to the phase that maximises its real part, normalised to a
// largest |entry| of 1.
std::vector<double> real_shape(const std::vector<std::complex<double>>& c);

}  // namespace cdpr::host
