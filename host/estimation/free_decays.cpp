#include "cdpr/host/estimation/free_decays.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "cdpr/host/estimation/mode_pairing.hpp"

namespace cdpr::host {
namespace {

Error bad(std::string message) {
  return make_error(Status::kInvalidArgument, std::move(message));
}

// Per channel: the median.
Eigen::RowVectorXd medians(const Eigen::MatrixXd& y) {
  Eigen::RowVectorXd m(y.cols());
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    std::vector<double> v(y.col(c).data(), y.col(c).data() + y.rows());
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    m[c] = v[v.size() / 2];
  }
  return m;
}

// Centred moving averages over 2·half + 1 samples (shorter at the ends), by cumulative sums.
Eigen::MatrixXd moving_average(const Eigen::MatrixXd& x, int half) {
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(n + 1, x.cols());
  for (Eigen::Index k = 0; k < n; ++k) sum.row(k + 1) = sum.row(k) + x.row(k);
  Eigen::MatrixXd out(n, x.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index a = std::max<Eigen::Index>(0, k - half), b = std::min<Eigen::Index>(n, k + half + 1);
    out.row(k) = (sum.row(b) - sum.row(a)) / static_cast<double>(b - a);
  }
  return out;
}

// Per channel the median of x's rows [k − reach, k + reach] ∩ [first, last), computed every `stride`
// rows and held between them.
Eigen::MatrixXd running_median(const Eigen::MatrixXd& x, int first, int last, int reach, int stride) {
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd out(n, x.cols());
  Eigen::RowVectorXd m = medians(x.middleRows(first, last - first));
  for (Eigen::Index k = 0; k < n; ++k) {
    if ((k - first) % stride == 0 || k == 0) {
      const Eigen::Index a = std::max<Eigen::Index>(first, std::min<Eigen::Index>(k, last - 1) - reach);
      const Eigen::Index b = std::min<Eigen::Index>(last, std::max<Eigen::Index>(k, first) + reach + 1);
      m = medians(x.middleRows(a, b - a));
    }
    out.row(k) = m;
  }
  return out;
}

struct Contact {
  int first = 0, last = 0;  // samples: the averaged offset large beside the oscillation
  int release = 0;          // sample: the offset down to half its peak after the peak (the hand let go)
};

// The contacts: where the record's offset from rest, averaged over three boxes of `window`: a swing
// at f >= 1/window leaks into that average at most |sinc|³ ≈ 1 % of its amplitude (two boxes: 4.7 %,
// too near a small push's 8-16 % beside a platform already swinging), while a hand holding the platform displaced moves
// it by about the displacement. Entered above offset_ratio × the oscillation's amplitude (and 5 % of the largest
// offset, the noise's floor), left below half of both (hysteresis: a contact is not cut in two by the ring of its own
// rise). Within a window of the record's ends the average is one-sided: no contact starts there, one on stays on.
std::vector<Contact> find_contacts(const OscillationRecord& r, const DecayOptions& o, int half) {
  const int n = r.samples(), edge = std::min(3 * half, n / 4);
  const Eigen::MatrixXd mean = moving_average(moving_average(moving_average(r.y, half), half), half);
  const Eigen::MatrixXd about = r.y - mean;
  const Eigen::VectorXd power = moving_average(about.rowwise().squaredNorm(), half).col(0);
  // The rest: the average's running median over ±4 windows (free most of the time, it sits at the
  // rest then; the record's own median is pulled by a contact's share of the samples, ~A·sin(π ε / 2)
  // for a swing). Running, because a wide swing's mean is not the rest: on unibo-4cable at ~9 mm it
  // sits 10 % of the amplitude away, a different place in every decay.
  const Eigen::MatrixXd rest = running_median(mean, edge, n - edge, 8 * half, std::max(1, half / 2));
  const Eigen::VectorXd offset = (mean - rest).rowwise().norm();
  const double floor = 0.05 * offset.segment(edge, n - 2 * edge).maxCoeff();
  auto above = [&](int k, double scale) {
    return offset[k] > scale * floor && offset[k] > scale * o.offset_ratio * std::sqrt(2.0 * power[k]);
  };
  std::vector<Contact> contacts;
  bool on = false;
  for (int k = edge; k < n - edge; ++k) {
    on = on ? above(k, 0.5) : above(k, 1.0);
    if (!on) continue;
    if (!contacts.empty() && k - contacts.back().last <= 2 * half)
      contacts.back().last = k;  // one contact, not two
    else
      contacts.push_back({k == edge ? 0 : k, k, k});
  }
  if (on) contacts.back().last = n - 1;  // still on at the record's end
  for (Contact& c : contacts) {
    int peak = c.first;
    for (int k = c.first; k <= c.last; ++k) peak = offset[k] > offset[peak] ? k : peak;
    // The hand lets go in a fraction of a period: the averaged offset's fall through half its peak
    // (a step through a symmetric average crosses its half at the step; the push's rise is slower, so
    // the peak is a little below the held offset and the crossing a little late).
    c.release = peak;
    while (c.release < n - 1 && offset[c.release] > 0.5 * offset[peak]) ++c.release;
  }
  return contacts;
}

OscillationRecord slice(const OscillationRecord& r, int first, int last) {
  OscillationRecord s;
  s.names = r.names;
  s.t.assign(r.t.begin() + first, r.t.begin() + last + 1);
  s.y = r.y.middleRows(first, last - first + 1);
  return s;
}

// Why a decay's estimate cannot be used ("" when it can).
std::string refusal(const FrequencyEstimate& e) {
  if (!e.ok()) return e.error.empty() ? std::string(status_name(e.status)) : e.error;
  if (e.termination == "NO_CONVERGENCE") return "the fit did not converge (NO_CONVERGENCE)";
  if (e.modes.empty()) return "no mode found";
  return "";
}

// Why a mode of a decay cannot be used ("" when it can): no finite σ, or a negative damping ratio
// beyond 2σ (a growing oscillation is not a free decay: a push inside, or a fit gone wrong).
std::string unusable(const EstimatedMode& m) {
  if (!(std::isfinite(m.uncertainty_hz) && m.uncertainty_hz > 0.0))
    return fmt::format("{:.4f} Hz: no finite uncertainty", m.frequency_hz);
  const double s = std::isfinite(m.damping_sigma) ? m.damping_sigma : 0.0;
  if (m.damping + 2.0 * s < 0.0)
    return fmt::format("{:.4f} Hz: negative damping ratio {:.3g} +- {:.2g}", m.frequency_hz, m.damping, s);
  return "";
}

Eigen::VectorXcd shape_of(const EstimatedMode& m) {
  Eigen::VectorXcd v(static_cast<Eigen::Index>(m.complex_shape.size()));
  for (std::size_t c = 0; c < m.complex_shape.size(); ++c) v[c] = m.complex_shape[c];
  return v;
}

struct Member {
  int decay;
  const EstimatedMode* mode;
};

// Modes of all decays grouped: each group one mode, at most one member per decay.
std::vector<std::vector<Member>> group_modes(const std::vector<FreeDecay>& decays, const DecayOptions& o) {
  std::vector<Member> all;
  for (std::size_t d = 0; d < decays.size(); ++d)
    if (decays[d].refused.empty())
      for (const EstimatedMode& m : decays[d].estimate.modes)
        if (unusable(m).empty()) all.push_back({static_cast<int>(d), &m});
  // Largest amplitude first: the clearest member founds its group.
  std::sort(all.begin(), all.end(),
            [](const Member& a, const Member& b) { return a.mode->amplitude > b.mode->amplitude; });
  std::vector<std::vector<Member>> groups;
  for (const Member& m : all) {
    std::vector<Member>* home = nullptr;
    for (std::vector<Member>& g : groups) {
      const EstimatedMode& lead = *g.front().mode;
      const bool taken = std::any_of(g.begin(), g.end(), [&](const Member& x) { return x.decay == m.decay; });
      if (!taken && std::fabs(m.mode->frequency_hz - lead.frequency_hz) < o.match * lead.frequency_hz &&
          mac(shape_of(lead), shape_of(*m.mode)) >= 0.8) {
        home = &g;
        break;
      }
    }
    if (home)
      home->push_back(m);
    else
      groups.push_back({m});
  }
  return groups;
}

// The squared amplitude a mode has on average over a decay of `duration` s: A₀² (1 − e^{−x}) / x with
// x = 2ζω·duration (a constant-frequency fit gives about the frequency at this amplitude).
double mean_square(const EstimatedMode& m, double duration) {
  const double x = 2.0 * m.damping * 2.0 * 3.14159265358979323846 * m.frequency_hz * duration;
  const double g = std::isfinite(x) && x > 1e-9 ? (1.0 - std::exp(-x)) / x : 1.0;
  return m.amplitude * m.amplitude * g;
}

struct LinearFit {
  Eigen::VectorXd x;
  Eigen::MatrixXd cov;  // scaled by the Birge ratio² (at least 1)
  double birge = 1.0;
  bool ok = false;  // full rank and at least one degree of freedom
};

// Weighted least squares f ≈ X·x (weights 1/σ²), the covariance scaled by max(1, χ²/(n − p)).
LinearFit weighted_fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& f, const Eigen::VectorXd& sigma) {
  LinearFit out;
  const Eigen::Index n = X.rows(), p = X.cols();
  if (n <= p) return out;
  const Eigen::MatrixXd A = sigma.cwiseInverse().asDiagonal() * X;
  const Eigen::VectorXd b = f.cwiseQuotient(sigma);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < p) return out;
  out.x = qr.solve(b);
  const double chi2 = (A * out.x - b).squaredNorm();
  out.birge = std::max(1.0, std::sqrt(chi2 / static_cast<double>(n - p)));
  out.cov = (A.transpose() * A).inverse() * out.birge * out.birge;
  out.ok = out.cov.allFinite();
  return out;
}

// Per mode the small-amplitude frequency: f = f₀ + Σ_j b_j ⟨A_j²⟩ over the decays in which every mode
// was found (a pendulum's frequency falls with its own swing and with the others': the coupled
// backbone), f₀ and its σ; with fewer such decays than modes + 2, f = f₀ + b ⟨A²⟩ of its own amplitude
// (at least 3 decays); fewer: the weighted mean, which is the frequency at the decays' amplitude.
void small_amplitude(std::vector<DecayMode>& modes) {
  const int p = static_cast<int>(modes.size());
  for (DecayMode& m : modes) {
    const int n = static_cast<int>(m.f.size());
    std::vector<int> rows;  // this mode's entries whose decay has every mode
    std::vector<std::vector<double>> a2;
    for (int i = 0; i < n; ++i) {
      std::vector<double> row;
      for (const DecayMode& other : modes) {
        const auto at = std::find(other.decay.begin(), other.decay.end(), m.decay[i]);
        if (at == other.decay.end()) break;
        const double a = other.amplitude[static_cast<std::size_t>(at - other.decay.begin())];
        row.push_back(a * a);
      }
      if (static_cast<int>(row.size()) == p) rows.push_back(i), a2.push_back(row);
    }
    const bool coupled = static_cast<int>(rows.size()) >= p + 2;
    if (!coupled) {  // own amplitude only
      rows.clear();
      a2.clear();
      for (int i = 0; i < n; ++i) rows.push_back(i), a2.push_back({m.amplitude[i] * m.amplitude[i]});
    }
    const int k = static_cast<int>(rows.size()), q = static_cast<int>(a2.empty() ? 0 : a2[0].size());
    Eigen::MatrixXd X(k, q + 1);
    Eigen::VectorXd f(k), s(k);
    for (int r = 0; r < k; ++r) {
      X(r, 0) = 1.0;
      for (int j = 0; j < q; ++j) X(r, j + 1) = a2[r][j];
      f[r] = m.f[rows[r]];
      s[r] = m.sigma[rows[r]];
    }
    const int own = coupled ? static_cast<int>(&m - modes.data()) : 0;
    const LinearFit backbone = weighted_fit(X, f, s);
    if (backbone.ok) {
      m.backbone = true;
      m.frequency_hz = backbone.x[0];
      m.sigma_hz = std::sqrt(backbone.cov(0, 0));
      m.birge = backbone.birge;
      m.slope = backbone.x[own + 1];
      m.slope_sigma = std::sqrt(backbone.cov(own + 1, own + 1));
      m.note = fmt::format("f0 of f = f0 + {} over {} decays", coupled ? "sum_j b_j A_j^2" : "b A^2", k);
      continue;
    }
    const LinearFit mean = weighted_fit(Eigen::MatrixXd::Ones(n, 1), Eigen::Map<const Eigen::VectorXd>(m.f.data(), n),
                                        Eigen::Map<const Eigen::VectorXd>(m.sigma.data(), n));
    m.frequency_hz = n == 1 ? m.f[0] : mean.x[0];
    m.sigma_hz = n == 1 ? m.sigma[0] : std::sqrt(mean.cov(0, 0));
    m.birge = n == 1 ? 1.0 : mean.birge;
    m.note = n == 1 ? "one decay: the frequency at its amplitude, no scatter between decays to check the sigma against"
                    : "too few decays (or amplitudes) to extrapolate: the mean, the frequency at the decays' amplitude";
  }
}

// The decays: from a window's quarter after one contact's release to a half window before the next
// contact's start (the average sees a push coming up to a window ahead of it; the release found is
// within about a quarter window of the hand's letting go).
std::vector<FreeDecay> cut_decays(const OscillationRecord& r, const DecayOptions& o, int half,
                                  const std::vector<Contact>& contacts) {
  std::vector<FreeDecay> decays;
  const int n = r.samples();
  const int after = half / 2, before = half,
            shortest = std::max(kMinRecordSamples, static_cast<int>(o.min_decay / r.sample_period()));
  struct Stretch {
    int first, last, release;
  };
  std::vector<Stretch> stretches;
  if (contacts.empty() || contacts.front().first > 0)  // the record began free (or at rest)
    stretches.push_back({0, (contacts.empty() ? n : contacts.front().first - before) - 1, -1});
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    const int first = std::max(contacts[c].release + after, contacts[c].last + 1 - 2 * half);
    const int last = (c + 1 < contacts.size() ? contacts[c + 1].first - before : n) - 1;
    stretches.push_back({first, std::min(last, n - 1), contacts[c].release});
  }
  for (const Stretch& s : stretches) {
    if (s.last - s.first + 1 < shortest) continue;
    FreeDecay d;
    d.start = r.t[s.first];
    d.end = r.t[s.last];
    d.release = s.release >= 0 ? r.t[s.release] : -1.0;
    d.estimate = estimate_pencil(slice(r, s.first, s.last), o.pencil);
    d.refused = refusal(d.estimate);
    for (const EstimatedMode& m : d.estimate.modes)
      if (d.refused.empty() && !unusable(m).empty()) d.dropped.push_back(unusable(m));
    decays.push_back(std::move(d));
  }
  return decays;
}

// A decay the free-decay model does not explain: its fit's residual above 3× the median of the
// decays' (with at least 3 used; a free decay's is the markers' noise) — a push the offset missed, or
// something else on the platform. Refused, the residuals said.
void refuse_unexplained(std::vector<FreeDecay>& decays) {
  std::vector<double> rms;
  for (const FreeDecay& d : decays)
    if (d.refused.empty()) rms.push_back(d.estimate.noise_rms);
  if (rms.size() < 3) return;
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  const double median = rms[rms.size() / 2];
  for (FreeDecay& d : decays)
    if (d.refused.empty() && d.estimate.noise_rms > 3.0 * median)
      d.refused = fmt::format(
          "the free-decay model leaves a residual of {:.3g}, {:.1f}x the decays' median {:.3g} "
          "(a push inside?)",
          d.estimate.noise_rms, d.estimate.noise_rms / median, median);
}

}  // namespace

Result<DecayAnalysis> analyse_free_decays(const OscillationRecord& record, const DecayOptions& given) {
  if (const Error e = check_record(record)) return e;
  DecayOptions o = given;
  if (!(o.window > 0.0) || !(o.min_decay > 0.0) || !(o.offset_ratio > 0.0) || o.modes < 0 || o.modes > 18 ||
      !(o.match > 0.0 && o.match < 1.0))
    return bad("decays: window, shortest decay and offset ratio positive; 0 to 18 modes; match in (0, 1)");
  if (o.modes > 0) o.pencil.max_modes = o.modes + 2;  // room for what the model does not have
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * o.window / record.sample_period())));
  DecayAnalysis out;
  const std::vector<Contact> contacts = find_contacts(record, o, half);
  out.contacts = static_cast<int>(contacts.size());
  for (const Contact& c : contacts) out.pushes.push_back({record.t[c.first], record.t[c.release]});
  out.decays = cut_decays(record, o, half, contacts);
  refuse_unexplained(out.decays);
  int usable_decays = 0;
  for (const FreeDecay& d : out.decays) usable_decays += d.refused.empty() ? 1 : 0;
  if (usable_decays == 0) {
    std::string why;
    for (const FreeDecay& d : out.decays) why += fmt::format("; {:.2f}-{:.2f} s: {}", d.start, d.end, d.refused);
    return make_error(Status::kNoConvergence,
                      fmt::format("no free decay gives a mode ({} push(es) found, {} decay(s) of at least {:.3g} s{})",
                                  out.contacts, out.decays.size(), o.min_decay, why));
  }
  std::vector<std::vector<Member>> groups = group_modes(out.decays, o);
  std::stable_sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  const int need = usable_decays == 1 ? 1 : std::max(2, (usable_decays + 1) / 2);
  for (const std::vector<Member>& g : groups) {
    if (static_cast<int>(g.size()) < need || (o.modes > 0 && static_cast<int>(out.modes.size()) == o.modes)) continue;
    DecayMode m;
    for (const Member& x : g) {
      m.decay.push_back(x.decay);
      m.f.push_back(x.mode->frequency_hz);
      m.sigma.push_back(x.mode->uncertainty_hz);
      const FreeDecay& d = out.decays[static_cast<std::size_t>(x.decay)];
      m.amplitude.push_back(std::sqrt(mean_square(*x.mode, d.end - d.start)));
      m.damping.push_back(x.mode->damping);
    }
    m.shape = g.front().mode->shape;
    out.modes.push_back(std::move(m));
  }
  if (out.modes.empty()) {
    std::string why;
    for (const FreeDecay& d : out.decays)
      for (const std::string& x : d.dropped) why += fmt::format("; {:.2f}-{:.2f} s: {}", d.start, d.end, x);
    return make_error(Status::kNoConvergence,
                      fmt::format("no mode found in at least {} of {} usable decays{}", need, usable_decays, why));
  }
  small_amplitude(out.modes);
  if (o.modes > 0 && static_cast<int>(out.modes.size()) < o.modes)
    out.notes.push_back(fmt::format("{} of the robot's {} modes found in at least {} of {} decays", out.modes.size(),
                                    o.modes, need, usable_decays));
  std::sort(out.modes.begin(), out.modes.end(),
            [](const DecayMode& a, const DecayMode& b) { return a.frequency_hz < b.frequency_hz; });
  return out;
}

}  // namespace cdpr::host
