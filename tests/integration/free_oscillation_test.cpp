// Section V on the simulated robot: free-oscillation experiments on the plant (stiff cables, 10 s at
// 100 Hz, 5 markers with 0.1 mm noise, released 1 mm from rest) at 30 equilibria per architecture, both estimators,
// modes paired with the model's by MAC. The pencil + Ceres estimates match the model within 0.1 %; the paper's FFT
// pipeline is reported beside them (the analogue of Tables 3-4), and one equilibrium per architecture has two modes
// closer than 0.1 Hz.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "cdpr/host/estimation/oscillation_campaign.hpp"
#include "test_support.hpp"

namespace cdpr::host {
namespace {

TEST(FreeOscillation, CampaignsMatchTheModelWithinAThousandthAndTheFftIsReportedBeside) {
  for (const char* name : {"unibo-4cable", "unibo-3cable", "unibo-2cable"}) {
    const Robot robot = test::load_robot(name);
    CampaignSettings s;
    s.experiment.plant.ea = 1e8;  // stiff: the elastic shift of the frequencies below 0.02 %
    Result<CampaignResult> ran = run_campaign(robot, s);
    ASSERT_TRUE(ran) << name << ": " << ran.error().message;
    const CampaignResult& r = *ran;
    ASSERT_EQ(static_cast<int>(r.cases.size()), s.equilibria);
    std::printf("%s: %d equilibria (%d tried), EA %.0e N, noise %.2f mm\n", name, s.equilibria, r.attempts,
                s.experiment.plant.ea, 1e3 * s.experiment.noise);
    std::printf(
        "  mode | pencil found  mean |df|%%   max |df|%% (case)  mean sigma%% | fft found  mean |df|%%  max |df|%% "
        "(case)  mean sigma%% (eq. 59)\n");
    for (const ModeStatistics& m : r.modes)
      std::printf("  %4d | %6d      %9.4f   %9.4f (%2d)   %9.4f  | %6d    %9.3f  %9.3f (%2d)   %9.3f\n", m.mode,
                  m.found_pencil, m.mean_pencil, m.max_pencil, m.max_pencil_case, m.mean_sigma_pencil, m.found_fft,
                  m.mean_fft, m.max_fft, m.max_fft_case, m.mean_sigma_fft);
    for (std::size_t k = 0; k < r.cases.size(); ++k) {
      const CampaignCase& c = r.cases[k];
      EXPECT_EQ(c.experiment.slack_events, 0) << name << " case " << k + 1;
      ASSERT_TRUE(c.pencil.ok()) << name << " case " << k + 1 << ": " << c.pencil.error;
      for (int j = 0; j < c.experiment.model.modal.lambda; ++j) {
        const double e = relative_error_pct(c, j, true);
        ASSERT_TRUE(std::isfinite(e)) << name << " case " << k + 1 << " mode " << j + 1 << " not found";
        // Within 0.1 %, or within 4σ where the noise allows no better (the 2-cable robot's 0.5 Hz
        // mode rings 5 times in 10 s: σ 0.05 %).
        const double sigma =
            100.0 * c.pencil.modes[c.pencil_pair[j]].uncertainty_hz / c.experiment.model.modal.frequencies_hz[j];
        EXPECT_LT(std::fabs(e), std::max(0.1, 4.0 * sigma)) << name << " case " << k + 1 << " mode " << j + 1;
        EXPECT_LT(std::fabs(e), 0.25) << name << " case " << k + 1 << " mode " << j + 1;
      }
      if (c.close_pair) {
        std::printf("  close pair: case %zu, model", k + 1);
        for (int j = 0; j < c.experiment.model.modal.lambda; ++j)
          std::printf(" %.4f", c.experiment.model.modal.frequencies_hz[j]);
        std::printf(" Hz (gap %.3f Hz); pencil", c.min_gap_hz);
        for (const EstimatedMode& m : c.pencil.modes) std::printf(" %.4f", m.frequency_hz);
        std::printf("; fft");
        for (const EstimatedMode& m : c.fft.modes) std::printf(" %.4f", m.frequency_hz);
        std::printf("\n");
      }
    }
    bool have_close = false;
    for (const CampaignCase& c : r.cases) have_close = have_close || (c.close_pair && c.min_gap_hz < 0.1);
    EXPECT_TRUE(have_close) << name << ": no equilibrium with modes closer than 0.1 Hz";
    // The paper's pipeline is coarser, and it must be: compare the two on the same records.
    for (const ModeStatistics& m : r.modes) {
      EXPECT_LT(m.mean_pencil, 0.1) << name << " mode " << m.mode;
      EXPECT_LT(m.mean_pencil, m.mean_fft) << name << " mode " << m.mode;
    }
  }
}

// Without marker noise what remains is the plant against the model: within 0.1 % when released
// 0.3 mm from rest (stiff cables; 0.002-0.06 %). At 1 mm the 2-cable robot's second mode already rings 0.19 % low:
// the model is the linearisation, and the plant is not linear.
TEST(FreeOscillation, WithoutNoiseThePlantRingsAtTheModelsFrequencies) {
  for (const char* name : {"unibo-4cable", "unibo-3cable", "unibo-2cable"}) {
    const Robot robot = test::load_robot(name);
    CampaignSettings s;
    s.equilibria = 5;
    s.seed = 5;
    s.experiment.displacement = 0.3e-3;
    s.close_pair_hz = 0.0;
    s.experiment.plant.ea = 1e8;
    s.experiment.noise = 0.0;
    Result<CampaignResult> ran = run_campaign(robot, s);
    ASSERT_TRUE(ran) << name << ": " << ran.error().message;
    const CampaignResult& r = *ran;
    double worst = 0.0;
    for (const CampaignCase& c : r.cases)
      for (int j = 0; j < c.experiment.model.modal.lambda; ++j) {
        const double e = relative_error_pct(c, j, true);
        ASSERT_TRUE(std::isfinite(e)) << name;
        worst = std::max(worst, std::fabs(e));
      }
    std::printf("%s, no noise: worst |df| %.4f %% over %d equilibria\n", name, worst, s.equilibria);
    EXPECT_LT(worst, 0.1) << name;
  }
}

TEST(FreeOscillation, BadSettingsAreRefused) {
  const Robot robot = test::load_robot("unibo-2cable");
  FreeOscillationSettings s;
  s.rate = -1;
  VecN<double> l(2);
  l << 1.2, 1.2;
  const Result<FreeOscillationExperiment> e = run_free_oscillation(robot, l, Vec6<double>::Zero(), s);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().status, Status::kInvalidArgument);
  EXPECT_NE(e.error().message.find("rate"), std::string::npos) << e.error().message;
}

}  // namespace
}  // namespace cdpr::host
