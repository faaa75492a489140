// Hand-excited records on the plant (issue 43): several pushes in one record (a force on the platform
// for a while, then its release), cut into free decays, the modes counted by the robot, and the
// small-amplitude frequencies against the plant's own linearised ones; over seeds, how often the
// interval covers the truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/estimation/free_decays.hpp"
#include "cdpr/host/estimation/pushed_oscillation.hpp"
#include "cdpr/kinematics/coordinate_split.hpp"
#include "test_support.hpp"

namespace cdpr::host {
namespace {

struct PushedRun {
  PushedOscillationExperiment x;
  DecayAnalysis a;
};

PushedRun pushed_run(std::uint64_t seed, double displacement) {
  const Robot robot = test::load_robot("unibo-4cable");
  CoordinateSplit split;
  default_controlled_split(robot.n, split);
  EquilibriumAnalysis at;
  EXPECT_EQ(analyse_at_controlled(robot, split, test::pose(1.2, -0.1, -0.5, 0, 0, 0), AnalysisOptions{}, at),
            Status::kOk);
  FreeOscillationSettings s;
  s.seed = seed;
  PushSettings p;
  p.displacement = displacement;
  Result<PushedOscillationExperiment> x = run_pushed_oscillation(robot, at.lengths, at.pose, s, p);
  EXPECT_TRUE(x) << x.error().message;
  PushedRun r;
  if (!x) return r;
  r.x = std::move(x).value();
  DecayOptions o;
  o.modes = r.x.model.modal.lambda;
  Result<DecayAnalysis> a = analyse_free_decays(r.x.record, o);
  EXPECT_TRUE(a) << a.error().message;
  if (a) r.a = std::move(a).value();
  return r;
}

// Seeds 1-3: every push found, every decay inside its free stretch (after the hand let go, before
// the next push), the release found never before the hand let go and within half a second after, two
// modes (the rigid model's count, no spurious one), each within 3σ of the plant's linearised frequency.
TEST(FreeDecays, SeveralPushesGiveTheirDecaysAndTheRobotsTwoModesWithinSigma) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const PushedRun r = pushed_run(seed, 3e-3);
    const PushedOscillationExperiment& x = r.x;
    ASSERT_EQ(x.model.modal.lambda, 2);
    ASSERT_EQ(x.plant_hz.size(), 2u);
    EXPECT_EQ(x.slack_events, 0);
    EXPECT_EQ(r.a.contacts, 6) << "seed " << seed;
    ASSERT_EQ(r.a.decays.size(), 6u) << "seed " << seed;
    for (std::size_t d = 0; d < r.a.decays.size(); ++d) {
      const FreeDecay& f = r.a.decays[d];
      EXPECT_TRUE(f.refused.empty()) << f.refused;
      EXPECT_GE(f.start, x.contact_end[d]) << d;
      if (d + 1 < x.contact_start.size()) {
        EXPECT_LE(f.end, x.contact_start[d + 1]) << d;
      }
      EXPECT_GT(f.end - f.start, 4.0) << d;
      EXPECT_GE(f.release, x.contact_end[d]) << d;
      EXPECT_LE(f.release, x.contact_end[d] + 0.5) << d;
    }
    ASSERT_EQ(r.a.modes.size(), 2u) << "seed " << seed;
    for (int j = 0; j < 2; ++j) {
      const DecayMode& m = r.a.modes[j];
      std::printf(
          "seed %d mode %d: plant %.5f Hz, small amplitude %.5f +- %.5f Hz (%s, Birge %.2f), error %.2f sigma\n",
          static_cast<int>(seed), j + 1, x.plant_hz[j], m.frequency_hz, m.sigma_hz, m.note.c_str(), m.birge,
          (m.frequency_hz - x.plant_hz[j]) / m.sigma_hz);
      EXPECT_TRUE(m.backbone);
      EXPECT_NEAR(m.frequency_hz, x.plant_hz[j], 3.0 * m.sigma_hz) << j;
      EXPECT_EQ(m.f.size(), 6u);
      // The backbone falls (a pendulum's): the decays' own frequencies below the plant's linearised one.
      EXPECT_LT(m.slope, 0.0) << j;
    }
  }
}

// The interval's coverage over seeds: the fraction of mode estimates whose small-amplitude frequency
// lies within 1σ and 2σ of the plant's linearised one (68 % and 95 % for an honest σ), and the σ not
// bought by size (its mean below 0.05 % at 3 mm). CDPR_DECAY_SEEDS=N for N seeds (default 4),
// CDPR_DECAY_DISPLACEMENT_MM for the pushes' size (default 3).
TEST(FreeDecays, TheIntervalCoversThePlantsFrequencyOverSeeds) {
  const char* env = std::getenv("CDPR_DECAY_SEEDS");
  const int seeds = env ? std::max(1, std::atoi(env)) : 4;
  const char* mm = std::getenv("CDPR_DECAY_DISPLACEMENT_MM");  // the pushes' size (default 3 mm)
  const double displacement = mm ? 1e-3 * std::atof(mm) : 3e-3;
  int within1 = 0, within2 = 0, total = 0, contacts = 0, decays = 0, holding = 0;
  double worst_pct[2] = {0.0, 0.0}, sum_pct[2] = {0.0, 0.0}, sum_sigma_pct[2] = {0.0, 0.0};
  for (int seed = 1; seed <= seeds; ++seed) {
    const PushedRun r = pushed_run(100 + static_cast<std::uint64_t>(seed), displacement);
    contacts += r.a.contacts;
    if (r.a.contacts != 6) {
      std::printf("seed %d: %d pushes found:", seed, r.a.contacts);
      for (const DecayAnalysis::Push& p : r.a.pushes) std::printf(" %.2f-%.2f s", p.start, p.release);
      std::printf("\n");
    }
    decays += static_cast<int>(r.a.decays.size());
    for (const FreeDecay& d : r.a.decays)  // no decay used holds the hand
      for (std::size_t k = 0; k < r.x.contact_start.size(); ++k)
        if (d.refused.empty() && d.start < r.x.contact_end[k] && d.end > r.x.contact_start[k]) {
          ++holding;
          std::printf("seed %d: the decay %.2f-%.2f s holds the push %.2f-%.2f s\n", seed, d.start, d.end,
                      r.x.contact_start[k], r.x.contact_end[k]);
        }
    ASSERT_EQ(r.a.modes.size(), 2u) << "seed " << seed;
    for (int j = 0; j < 2; ++j) {
      const DecayMode& m = r.a.modes[j];
      const double z = std::fabs(m.frequency_hz - r.x.plant_hz[j]) / m.sigma_hz;
      within1 += z <= 1.0 ? 1 : 0;
      within2 += z <= 2.0 ? 1 : 0;
      ++total;
      const double pct = 100.0 * std::fabs(m.frequency_hz / r.x.plant_hz[j] - 1.0);
      worst_pct[j] = std::max(worst_pct[j], pct);
      sum_pct[j] += pct;
      sum_sigma_pct[j] += 100.0 * m.sigma_hz / r.x.plant_hz[j];
    }
  }
  std::printf(
      "%d seeds: %d of %d pushes found, %d decays (%d holding a push); coverage over %d mode estimates: %d within 1 "
      "sigma "
      "(%.0f %%), %d within 2 sigma (%.0f %%)\n",
      seeds, contacts, 6 * seeds, decays, holding, total, within1, 100.0 * within1 / total, within2,
      100.0 * within2 / total);
  for (int j = 0; j < 2; ++j)
    std::printf("mode %d: mean |df| %.4f %%, worst %.4f %%, mean sigma %.4f %%\n", j + 1, sum_pct[j] / seeds,
                worst_pct[j], sum_sigma_pct[j] / seeds);
  // A push that hardly moves the platform (pushed along a stiff direction) may go unfound (1 of 120
  // over 20 seeds: the fit of the stretch that holds it at the markers' noise).
  EXPECT_GE(contacts, 6 * seeds - (seeds + 9) / 10);
  EXPECT_LE(holding, 6 * seeds - contacts);  // only an unfound push is inside a decay
  EXPECT_GE(within2, (total * 8 + 9) / 10);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(worst_pct[j], 0.2) << j;
    EXPECT_LT(sum_sigma_pct[j] / seeds, 0.05 * 3e-3 / displacement) << j;  // σ ∝ 1/amplitude
  }
}

// One release (as `cdpr experiment` records): no push found, the whole record one decay, its modes the
// pencil's on the whole record, said to be at the decay's amplitude (one decay: nothing to extrapolate).
TEST(FreeDecays, OneReleaseIsOneDecayWithThePencilsModes) {
  const Robot robot = test::load_robot("unibo-4cable");
  CoordinateSplit split;
  default_controlled_split(robot.n, split);
  EquilibriumAnalysis at;
  ASSERT_EQ(analyse_at_controlled(robot, split, test::pose(1.2, -0.1, -0.5, 0, 0, 0), AnalysisOptions{}, at),
            Status::kOk);
  const Result<FreeOscillationExperiment> x = run_free_oscillation(robot, at.lengths, at.pose, {});
  ASSERT_TRUE(x) << x.error().message;
  DecayOptions o;
  o.modes = 2;
  const Result<DecayAnalysis> a = analyse_free_decays(x->record, o);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->contacts, 0);
  ASSERT_EQ(a->decays.size(), 1u);
  ASSERT_EQ(a->modes.size(), 2u);
  PencilOptions p;
  p.max_modes = 4;
  const FrequencyEstimate whole = estimate_pencil(x->record, p);
  ASSERT_TRUE(whole.ok());
  for (int j = 0; j < 2; ++j) {
    EXPECT_FALSE(a->modes[j].backbone);
    EXPECT_NE(a->modes[j].note.find("one decay"), std::string::npos);
    EXPECT_NEAR(a->modes[j].frequency_hz, whole.modes[j].frequency_hz, 1e-9) << j;
    EXPECT_NEAR(a->modes[j].frequency_hz, x->model.modal.frequencies_hz[j], 0.02 * x->model.modal.frequencies_hz[j]);
  }
}

// A growing oscillation (negative damping: not a free decay; ζ ≈ −0.011) is refused in words, never
// reported with a σ.
TEST(FreeDecays, NegativeDampingIsRefusedInWords) {
  OscillationRecord r;
  r.names = {"x", "y"};
  const int n = 1000;
  r.t.resize(n);
  r.y.resize(n, 2);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (int k = 0; k < n; ++k) {
    r.t[k] = 0.01 * k;
    const double grow = std::exp(0.1 * r.t[k]);  // slower than the pencil's own cut (2/T)
    r.y(k, 0) = grow * std::sin(2.0 * 3.14159265358979 * 1.5 * r.t[k]) + noise(rng);
    r.y(k, 1) = 0.5 * grow * std::cos(2.0 * 3.14159265358979 * 1.5 * r.t[k]) + noise(rng);
  }
  const Result<DecayAnalysis> a = analyse_free_decays(r, DecayOptions{});
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().status, Status::kNoConvergence);
  EXPECT_NE(a.error().message.find("negative damping ratio"), std::string::npos) << a.error().message;
}

// A fit that does not converge is never reported: with one Ceres iteration allowed, every decay is
// refused with the reason, and the analysis says so in words (kNoConvergence), with no frequency.
TEST(FreeDecays, FitsThatDoNotConvergeAreRefusedInWords) {
  const PushedRun r = pushed_run(1, 3e-3);
  DecayOptions o;
  o.modes = 2;
  o.pencil.max_iterations = 1;
  const Result<DecayAnalysis> a = analyse_free_decays(r.x.record, o);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().status, Status::kNoConvergence);
  EXPECT_NE(a.error().message.find("no free decay gives a mode ("), std::string::npos) << a.error().message;
  EXPECT_NE(a.error().message.find("the fit did not converge (NO_CONVERGENCE)"), std::string::npos)
      << a.error().message;
}

}  // namespace
}  // namespace cdpr::host
