// The frequency estimators on synthetic records with a known truth: sums of damped sinusoids in
// white noise. The pencil + Ceres estimate against the Cramér–Rao bound (computed here from the
// Fisher information of the same model, by finite differences), close modes that the paper's FFT
// pipeline cannot separate, mode shapes, the low-pass filter, pairing by MAC, and bad records.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "cdpr/host/estimation/damped_sinusoid_fit.hpp"
#include "cdpr/host/estimation/fft_estimator.hpp"
#include "cdpr/host/estimation/mode_pairing.hpp"
#include "cdpr/host/estimation/oscillation_record.hpp"
#include "cdpr/host/estimation/pencil_estimator.hpp"

namespace cdpr::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Sine {
  double f, zeta;
  std::vector<double> amplitude;  // per channel
  std::vector<double> phase;      // per channel, rad
};

OscillationRecord synthetic(const std::vector<Sine>& modes, int channels, double rate, double duration, double noise,
                            std::uint64_t seed, double offset = 0.3) {
  OscillationRecord r;
  const int n = static_cast<int>(std::lround(duration * rate)) + 1;
  r.t.resize(n);
  r.y = Eigen::MatrixXd::Constant(n, channels, offset);
  for (int c = 0; c < channels; ++c) r.names.push_back("c" + std::to_string(c + 1));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  for (int k = 0; k < n; ++k) {
    r.t[k] = k / rate;
    for (int c = 0; c < channels; ++c) {
      for (const Sine& m : modes) {
        const double w = 2 * kPi * m.f;
        const double a = m.zeta * w / std::sqrt(1 - m.zeta * m.zeta);  // ω is the damped frequency
        r.y(k, c) += m.amplitude[c] * std::exp(-a * r.t[k]) * std::cos(w * r.t[k] + m.phase[c]);
      }
      r.y(k, c) += g(rng);
    }
  }
  return r;
}

// The Cramér–Rao bound on the frequency (Hz) of one damped sinusoid b + e^{−at}(A cos ωt + B sin ωt) in
// white noise σ, from the Fisher information JᵀJ/σ² with J by central differences.
double frequency_crb(double f, double zeta, double amplitude, double phase, double rate, double duration,
                     double sigma) {
  const double w = 2 * kPi * f;
  const double a = zeta * w / std::sqrt(1 - zeta * zeta);
  const double p0[5] = {0.3, a, w, amplitude * std::cos(phase), -amplitude * std::sin(phase)};
  const int n = static_cast<int>(std::lround(duration * rate)) + 1;
  Eigen::MatrixXd J(n, 5);
  for (int j = 0; j < 5; ++j) {
    double hi[5], lo[5];
    for (int i = 0; i < 5; ++i) hi[i] = lo[i] = p0[i];
    const double h = 1e-6 * std::max(1.0, std::fabs(p0[j]));
    hi[j] += h;
    lo[j] -= h;
    for (int k = 0; k < n; ++k) {
      const double t = k / rate;
      auto model = [&](const double* p) {
        return p[0] + std::exp(-p[1] * t) * (p[3] * std::cos(p[2] * t) + p[4] * std::sin(p[2] * t));
      };
      J(k, j) = (model(hi) - model(lo)) / (2 * h);
    }
  }
  const Eigen::MatrixXd fisher = J.transpose() * J / (sigma * sigma);
  return std::sqrt(fisher.inverse()(2, 2)) / (2 * kPi);
}

TEST(DampedSinusoidFit, AnalyticJacobianMatchesFiniteDifferences) {
  const int K = 2, n = 50;
  std::vector<double> t(n), y(n);
  for (int i = 0; i < n; ++i) {
    t[i] = 0.05 * i;
    y[i] = std::sin(3.0 * t[i]);
  }
  DampedSinusoidCost cost(t.data(), y.data(), n, 2.5, K);
  double theta[4] = {0.1, 6.0, 0.3, 11.0};
  double beta[5] = {0.2, 1.0, -0.5, 0.3, 0.7};
  double* params[2] = {theta, beta};
  std::vector<double> r(n), jt(n * 4), jb(n * 5);
  double* jac[2] = {jt.data(), jb.data()};
  ASSERT_TRUE(cost.Evaluate(params, r.data(), jac));
  double worst = 0.0;
  for (int block = 0; block < 2; ++block) {
    const int size = block == 0 ? 4 : 5;
    double* p = block == 0 ? theta : beta;
    for (int j = 0; j < size; ++j) {
      const double keep = p[j], h = 1e-6;
      std::vector<double> rp(n), rm(n);
      p[j] = keep + h;
      cost.Evaluate(params, rp.data(), nullptr);
      p[j] = keep - h;
      cost.Evaluate(params, rm.data(), nullptr);
      p[j] = keep;
      for (int i = 0; i < n; ++i) {
        const double fd = (rp[i] - rm[i]) / (2 * h);
        const double an = block == 0 ? jt[i * 4 + j] : jb[i * 5 + j];
        worst = std::max(worst, std::fabs(fd - an) / std::max(1.0, std::fabs(fd)));
      }
    }
  }
  EXPECT_LT(worst, 1e-7);
}

// Over 200 noise draws the refined frequency's scatter is at the Cramér–Rao bound and the reported
// σ says so; the paper's pipeline is reported beside (its error is set by its 0.01 Hz bins and the
// spectrum's shape, not by the noise).
TEST(PencilEstimator, FrequencyScatterIsAtTheCramerRaoBound) {
  const double f = 1.3, zeta = 0.005, rate = 100, duration = 10;
  for (double sigma : {0.02, 0.2}) {
    const double crb = frequency_crb(f, zeta, 1.0, 0.4, rate, duration, sigma);
    double sum2 = 0, bias = 0, reported = 0, fft2 = 0;
    const int trials = 200;
    for (int s = 0; s < trials; ++s) {
      const OscillationRecord r = synthetic({{f, zeta, {1.0}, {0.4}}}, 1, rate, duration, sigma, 1000 + s);
      PencilOptions o;
      o.max_modes = 1;
      const FrequencyEstimate e = estimate_pencil(r, o);
      ASSERT_TRUE(e.ok()) << e.error;
      ASSERT_EQ(e.modes.size(), 1u);
      const double err = e.modes[0].frequency_hz - f;
      sum2 += err * err;
      bias += err;
      reported += e.modes[0].uncertainty_hz;
      FftOptions fo;
      fo.max_modes = 1;
      const FrequencyEstimate ef = estimate_fft(r, fo);
      ASSERT_TRUE(ef.ok()) << ef.error;
      fft2 += std::pow(ef.modes[0].frequency_hz - f, 2);
    }
    const double rms = std::sqrt(sum2 / trials);
    std::printf(
        "noise %.2f: CRB %.3e Hz, pencil rms %.3e Hz (%.2f x CRB), bias %.1e Hz, reported sigma %.3e Hz; paper's "
        "FFT rms %.3e Hz\n",
        sigma, crb, rms, rms / crb, bias / trials, reported / trials, std::sqrt(fft2 / trials));
    EXPECT_LT(rms / crb, 1.25);
    EXPECT_GT(rms / crb, 0.75);
    EXPECT_NEAR(reported / trials / crb, 1.0, 0.15);
    EXPECT_LT(std::fabs(bias / trials), 3 * rms / std::sqrt(trials) + 1e-12);
  }
}

// 1.50 and 1.54 Hz: closer than the 0.1 Hz that 10 s resolve. The pencil separates them; the paper's
// FFT sees one peak.
TEST(PencilEstimator, ResolvesTwoModesCloserThanTheFftBin) {
  const std::vector<Sine> modes = {{1.50, 0.004, {1.0, 0.6, -0.3}, {0.0, 0.2, 0.0}},
                                   {1.54, 0.004, {0.8, -0.7, 0.9}, {1.0, 1.0, 1.2}}};
  const OscillationRecord r = synthetic(modes, 3, 100, 10, 0.01, 7);
  PencilOptions o;
  o.max_modes = 2;
  const FrequencyEstimate e = estimate_pencil(r, o);
  ASSERT_TRUE(e.ok()) << e.error;
  ASSERT_EQ(e.modes.size(), 2u);
  for (int j = 0; j < 2; ++j) {
    const double err = e.modes[j].frequency_hz - modes[j].f;
    std::printf("pencil mode %d: %.5f Hz (truth %.2f, error %+.2e, sigma %.1e)\n", j + 1, e.modes[j].frequency_hz,
                modes[j].f, err, e.modes[j].uncertainty_hz);
    EXPECT_LT(std::fabs(err), 5 * e.modes[j].uncertainty_hz + 1e-9);
    EXPECT_LT(std::fabs(err), 1e-3);
  }
  FftOptions fo;
  fo.max_modes = 2;
  const FrequencyEstimate ef = estimate_fft(r, fo);
  ASSERT_TRUE(ef.ok()) << ef.error;
  int near_both = 0;
  for (const Sine& m : modes)
    for (const EstimatedMode& em : ef.modes)
      if (std::fabs(em.frequency_hz - m.f) < 0.01) ++near_both;
  std::printf("paper's FFT: %zu mode(s):", ef.modes.size());
  for (const EstimatedMode& em : ef.modes) std::printf(" %.4f Hz", em.frequency_hz);
  std::printf("\n");
  EXPECT_LT(near_both, 2) << "the FFT pipeline cannot resolve modes 0.04 Hz apart in 10 s";
}

TEST(PencilEstimator, ModeShapesDampingAndWellSeparatedModesAgainstTheFft) {
  const std::vector<Sine> modes = {{0.8, 0.01, {1.0, 0.5, -0.2, 0.0}, {0, 0, 0, 0}},
                                   {1.9, 0.003, {0.3, -0.6, 0.8, 0.4}, {0.5, 0.5, 0.5, 0.5}},
                                   {3.1, 0.002, {-0.2, 0.1, 0.4, 1.0}, {2.0, 2.0, 2.0, 2.0}}};
  const OscillationRecord r = synthetic(modes, 4, 100, 10, 0.005, 11);
  PencilOptions o;
  o.max_modes = 3;
  const FrequencyEstimate e = estimate_pencil(r, o);
  ASSERT_TRUE(e.ok()) << e.error;
  ASSERT_EQ(e.modes.size(), 3u);
  const FrequencyEstimate ef = estimate_fft(r, FftOptions{3});
  ASSERT_TRUE(ef.ok()) << ef.error;
  ASSERT_EQ(ef.modes.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    const EstimatedMode& m = e.modes[j];
    Eigen::VectorXcd truth(4), est(4);
    for (int c = 0; c < 4; ++c) {
      truth[c] = modes[j].amplitude[c];
      est[c] = m.complex_shape[c];
    }
    const double shape_mac = mac(truth, est);
    std::printf(
        "mode %d: truth %.2f Hz zeta %.3f; pencil %.5f Hz (sigma %.1e) zeta %.5f (sigma %.1e) MAC %.6f; FFT %.4f "
        "Hz (spread %.1e, %d peaks)\n",
        j + 1, modes[j].f, modes[j].zeta, m.frequency_hz, m.uncertainty_hz, m.damping, m.damping_sigma, shape_mac,
        ef.modes[j].frequency_hz, ef.modes[j].uncertainty_hz, ef.modes[j].peaks);
    EXPECT_GT(shape_mac, 0.9999);
    EXPECT_NEAR(m.frequency_hz, modes[j].f, 5 * m.uncertainty_hz);
    EXPECT_NEAR(m.damping, modes[j].zeta, 5 * m.damping_sigma);
    EXPECT_NEAR(ef.modes[j].frequency_hz, modes[j].f, 0.02);  // its bins are 0.01 Hz
    EXPECT_GT(std::fabs(ef.modes[j].frequency_hz - modes[j].f), std::fabs(m.frequency_hz - modes[j].f));
  }
}

TEST(PencilEstimator, NoiseAloneIsNotAnOscillation) {
  const OscillationRecord r = synthetic({}, 3, 100, 10, 0.1, 3);
  const FrequencyEstimate e = estimate_pencil(r);
  EXPECT_EQ(e.status, Status::kNoConvergence) << e.modes.size() << " modes found in noise";
  EXPECT_NE(e.error.find("noise"), std::string::npos) << e.error;
}

TEST(ZeroPhaseLowpass, PassesTheModesKeepsTheirPhaseAndStopsAboveTheStopBand) {
  const double rate = 100;
  const int n = 1001;
  Eigen::VectorXd low(n), high(n);
  for (int k = 0; k < n; ++k) {
    low[k] = std::sin(2 * kPi * 2.0 * k / rate);
    high[k] = std::sin(2 * kPi * 20.0 * k / rate);
  }
  const Eigen::VectorXd fl = zero_phase_lowpass(low, rate, 10.0), fh = zero_phase_lowpass(high, rate, 10.0);
  // Away from the ends: the 2 Hz sine unchanged (no delay), the 20 Hz one gone.
  EXPECT_LT((fl - low).segment(200, 600).cwiseAbs().maxCoeff(), 6e-3);  // Hamming ripple, twice
  EXPECT_LT(fh.segment(200, 600).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(ModePairing, PairsByShapeNotByOrder) {
  Eigen::MatrixXcd model(3, 2), est(3, 3);
  model.col(0) << 1.0, 0.1, 0.0;
  model.col(1) << 0.0, 1.0, 0.5;
  est.col(0) << 0.05, 1.0, 0.45;    // model mode 2 (estimated lower)
  est.col(1) << 0.3, -0.2, 1.0;     // neither
  est.col(2) << -1.0, -0.12, 0.02;  // model mode 1, sign flipped
  std::vector<double> macs;
  const std::vector<int> p = pair_by_mac(model, est, 0.5, &macs);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], 2);
  EXPECT_EQ(p[1], 0);
  EXPECT_GT(macs[0], 0.99);
}

// Bad records: clear errors that name the row or the channel, for both methods.
TEST(OscillationRecord, BadRecordsAreRefusedNamingTheRowOrTheChannel) {
  auto csv = [](int rows, auto cell) {
    std::string s = "t,x,y\n";
    for (int k = 0; k < rows; ++k) s += cell(k);
    return s;
  };
  auto good_row = [](int k) {
    return std::to_string(0.01 * k) + "," + std::to_string(std::sin(0.1 * k)) + "," +
           std::to_string(std::cos(0.13 * k)) + "\n";
  };
  OscillationRecord r;
  std::string error;
  // The record of a CSV text, or false with the error's message in `error`.
  auto parse_csv = [](const std::string& text, OscillationRecord& record, std::string& message) {
    Result<OscillationRecord> parsed = parse_record_csv(text);
    if (!parsed) {
      message = parsed.error().message;
      return false;
    }
    record = std::move(parsed).value();
    return true;
  };
  // Ragged row.
  EXPECT_FALSE(parse_csv(csv(100, [&](int k) { return k == 41 ? std::string("0.41,1.0\n") : good_row(k); }), r, error));
  EXPECT_NE(error.find("row 42"), std::string::npos) << error;
  // Not a number.
  EXPECT_FALSE(
      parse_csv(csv(100, [&](int k) { return k == 9 ? std::string("0.09,abc,1\n") : good_row(k); }), r, error));
  EXPECT_NE(error.find("row 10"), std::string::npos) << error;
  EXPECT_NE(error.find("channel x"), std::string::npos) << error;
  // No header.
  EXPECT_FALSE(parse_csv("0,1,2\n0.01,1,2\n", r, error));
  EXPECT_NE(error.find("header"), std::string::npos) << error;
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {csv(20, good_row), "too short"},
      {csv(100, [&](int k) { return k == 57 ? std::string("0.57,nan,1\n") : good_row(k); }), "row 58, channel x"},
      {csv(100, [&](int k) { return k == 30 ? std::string("0.2,0.5,1\n") : good_row(k); }), "row 31"},
      {csv(100, [&](int k) { return std::to_string(0.01 * k) + "," + std::to_string(std::sin(0.1 * k)) + ",2.5\n"; }),
       "channel y is constant"},
      {csv(100,
           [&](int k) {
             return std::to_string(0.01 * k + (k == 50 ? 0.004 : 0.0)) + ",1," + std::to_string(k) + "\n";
           }),
       "row 51"},
  };
  for (const Case& c : cases) {
    ASSERT_TRUE(parse_csv(c.text, r, error)) << error;
    const FrequencyEstimate p = estimate_pencil(r), f = estimate_fft(r);
    EXPECT_EQ(p.status, Status::kInvalidArgument);
    EXPECT_EQ(f.status, Status::kInvalidArgument);
    EXPECT_NE(p.error.find(c.expect), std::string::npos) << p.error << " / expected: " << c.expect;
    EXPECT_EQ(p.error, f.error);
  }
}

}  // namespace
}  // namespace cdpr::host
