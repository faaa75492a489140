#include "cdpr/host/estimation/fft_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include <fmt/format.h>
#include <unsupported/Eigen/FFT>

namespace cdpr::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Peak {
  double f, a;
  std::complex<double> value;
  int channel;
};

}  // namespace

std::vector<double> real_shape(const std::vector<std::complex<double>>& c) {
  // The phase θ maximising Σ Re(c e^{−iθ})² is half the argument of Σ c².
  std::complex<double> s2 = 0.0;
  for (const auto& v : c) s2 += v * v;
  const std::complex<double> rot = std::polar(1.0, -0.5 * std::arg(s2));
  std::vector<double> r(c.size());
  double big = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    r[i] = (c[i] * rot).real();
    big = std::fmax(big, std::fabs(r[i]));
  }
  if (big > 0.0)
    for (double& v : r) v /= big;
  return r;
}

Eigen::VectorXd zero_phase_lowpass(const Eigen::VectorXd& x, double rate, double stop_band_hz) {
  if (!(stop_band_hz < 0.5 * rate)) return x;    // nothing above the stop band is representable
  const double fc = 0.75 * stop_band_hz / rate;  // cut-off, cycles per sample
  const double transition = 0.25 * stop_band_hz / rate;
  // Hamming: transition width ≈ 3.3 / taps.
  int half = static_cast<int>(std::ceil(3.3 / transition / 2.0));
  half = std::min(half, static_cast<int>(x.size()) / 3);
  Eigen::VectorXd h(2 * half + 1);
  for (int k = -half; k <= half; ++k) {
    const double sinc = k == 0 ? 2.0 * fc : std::sin(2.0 * kPi * fc * k) / (kPi * k);
    const double w = 0.54 + 0.46 * std::cos(kPi * k / half);
    h[k + half] = sinc * w;
  }
  h /= h.sum();
  // Odd reflection at both ends (as filtfilt does) so that the edges do not ring.
  const int n = static_cast<int>(x.size());
  const int pad = std::min(3 * half, n - 1);
  Eigen::VectorXd ext(n + 2 * pad);
  for (int k = 0; k < pad; ++k) ext[k] = 2.0 * x[0] - x[pad - k];
  ext.segment(pad, n) = x;
  for (int k = 0; k < pad; ++k) ext[pad + n + k] = 2.0 * x[n - 1] - x[n - 2 - k];
  auto pass = [&](const Eigen::VectorXd& in) {
    Eigen::VectorXd out(in.size());
    const int m = static_cast<int>(in.size());
    for (int i = 0; i < m; ++i) {
      double s = 0.0;
      for (int k = -half; k <= half; ++k) {
        const int j = std::clamp(i - k, 0, m - 1);
        s += h[k + half] * in[j];
      }
      out[i] = s;
    }
    return out;
  };
  Eigen::VectorXd y = pass(ext);
  y.reverseInPlace();
  y = pass(y);
  y.reverseInPlace();
  return y.segment(pad, n);
}

FrequencyEstimate estimate_fft(const OscillationRecord& record, const FftOptions& o) {
  FrequencyEstimate e;
  e.method = "fft";
  if (const Error bad = check_record(record)) {
    e.status = bad.status;
    e.error = bad.message;
    return e;
  }
  if (o.max_modes < 1 || !(o.padding >= 1.0) || !(o.peak_threshold > 0.0 && o.peak_threshold < 1.0) ||
      !(o.stop_band_hz > 0.0)) {
    e.status = Status::kInvalidArgument;
    e.error = "fft options: max_modes >= 1, padding >= 1, 0 < peak_threshold < 1, stop_band_hz > 0";
    return e;
  }
  const int n = record.samples();
  const double dt = record.sample_period();
  const double rate = 1.0 / dt;
  const double duration = n * dt;
  const int padded = static_cast<int>(std::lround(o.padding * n));
  const double bin = rate / padded;
  const double f_low = o.min_frequency_hz > 0.0 ? o.min_frequency_hz : 2.0 / duration;
  const double f_high = std::min(o.stop_band_hz, 0.5 * rate);
  Eigen::FFT<double> fft;
  std::vector<Peak> peaks;
  std::vector<double> in(padded, 0.0);
  std::vector<std::complex<double>> out;
  for (int c = 0; c < record.channels(); ++c) {
    Eigen::VectorXd x = zero_phase_lowpass(record.y.col(c), rate, o.stop_band_hz);
    x.array() -= x.mean();  // eq. (56)
    std::fill(in.begin(), in.end(), 0.0);
    for (int k = 0; k < n; ++k) in[k] = x[k];
    fft.fwd(out, in);
    const int half = padded / 2;
    std::vector<double> a(half + 1);
    for (int k = 0; k <= half; ++k) a[k] = 2.0 * std::abs(out[k]) / n;  // a sinusoid's amplitude at its peak
    double big = 0.0;
    for (int k = 1; k < half; ++k)
      if (k * bin > f_low && k * bin < f_high && a[k] >= a[k - 1] && a[k] > a[k + 1]) big = std::fmax(big, a[k]);
    if (!(big > 0.0)) continue;
    for (int k = 1; k < half; ++k)
      if (k * bin > f_low && k * bin < f_high && a[k] >= a[k - 1] && a[k] > a[k + 1] && a[k] >= o.peak_threshold * big)
        peaks.push_back({k * bin, a[k], 2.0 * out[k] / static_cast<double>(n), c});
  }
  if (peaks.empty()) {
    e.status = Status::kNoConvergence;
    e.error = fmt::format("no spectral peak between {:.3g} and {:.3g} Hz in any channel", f_low, f_high);
    return e;
  }
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.f < b.f; });
  // Groups: consecutive peaks closer than one native bin 1/T; within a group a channel's largest peak.
  const double resolution = 1.0 / duration;
  struct Group {
    std::vector<Peak> peaks;
    double weight = 0.0;
  };
  std::vector<Group> groups;
  for (const Peak& p : peaks) {
    if (groups.empty() || p.f - groups.back().peaks.back().f > resolution) groups.emplace_back();
    Group& g = groups.back();
    auto same = std::find_if(g.peaks.begin(), g.peaks.end(), [&](const Peak& q) { return q.channel == p.channel; });
    if (same == g.peaks.end()) {
      g.peaks.push_back(p);
    } else if (p.a > same->a) {
      *same = p;
    }
  }
  for (Group& g : groups) {
    std::sort(g.peaks.begin(), g.peaks.end(), [](const Peak& a, const Peak& b) { return a.f < b.f; });
    g.weight = 0.0;
    for (const Peak& p : g.peaks) g.weight += p.a;
  }
  std::sort(groups.begin(), groups.end(), [](const Group& a, const Group& b) { return a.weight > b.weight; });
  if (static_cast<int>(groups.size()) > o.max_modes) groups.resize(o.max_modes);
  for (const Group& g : groups) {
    EstimatedMode m;
    double f = 0.0;
    for (const Peak& p : g.peaks) f += p.a * p.f;
    f /= g.weight;  // eq. (58)
    double var = 0.0;
    for (const Peak& p : g.peaks) var += p.a * (p.f - f) * (p.f - f);
    m.frequency_hz = f;
    m.uncertainty_hz = std::sqrt(var / g.weight);  // eq. (59), in Hz (÷ f for the paper's σ%)
    m.peaks = static_cast<int>(g.peaks.size());
    m.complex_shape.assign(record.channels(), 0.0);
    for (const Peak& p : g.peaks) {
      m.complex_shape[p.channel] = p.value;
      m.amplitude = std::fmax(m.amplitude, p.a);
    }
    m.shape = real_shape(m.complex_shape);
    e.modes.push_back(std::move(m));
  }
  std::sort(e.modes.begin(), e.modes.end(),
            [](const EstimatedMode& a, const EstimatedMode& b) { return a.frequency_hz < b.frequency_hz; });
  return e;
}

}  // namespace cdpr::host
