// Input shapers against published tables, the paper's eq. (70), insensitivity widths, the band
// shaper on a dense grid, convolution and validation.
#include <gtest/gtest.h>

#include <cmath>

#include "cdpr/capacity.hpp"
#include "cdpr/motion/band_shaper.hpp"
#include "cdpr/motion/input_shaper.hpp"

namespace cdpr {
namespace {

void expect_shaper(const InputShaper& s, std::initializer_list<double> a, std::initializer_list<double> t, double tol) {
  ASSERT_EQ(s.count, static_cast<int>(a.size()));
  int i = 0;
  for (double v : a) EXPECT_NEAR(s.impulses[i++].a, v, tol) << "amplitude " << i - 1;
  i = 0;
  for (double v : t) EXPECT_NEAR(s.impulses[i++].t, v, tol) << "time " << i - 1;
}

TEST(InputShaper, PublishedTablesAt1p7HzUndamped) {
  InputShaper s;
  ASSERT_EQ(design_shaper(ShaperKind::kZv, 1.7, 0.0, 0.05, s), Status::kOk);
  expect_shaper(s, {0.5, 0.5}, {0.0, 0.29412}, 1e-5);
  ASSERT_EQ(design_shaper(ShaperKind::kZvd, 1.7, 0.0, 0.05, s), Status::kOk);
  expect_shaper(s, {0.25, 0.5, 0.25}, {0.0, 0.29412, 0.58824}, 1e-5);
  ASSERT_EQ(design_shaper(ShaperKind::kZvdd, 1.7, 0.0, 0.05, s), Status::kOk);
  expect_shaper(s, {0.125, 0.375, 0.375, 0.125}, {0.0, 0.29412, 0.58824, 0.88235}, 1e-5);
  ASSERT_EQ(design_shaper(ShaperKind::kMzv, 1.7, 0.0, 0.05, s), Status::kOk);
  expect_shaper(s, {0.29289, 0.41421, 0.29289}, {0.0, 0.22059, 0.44118}, 1e-5);
  ASSERT_EQ(design_shaper(ShaperKind::kEi, 1.7, 0.0, 0.05, s), Status::kOk);
  expect_shaper(s, {0.2625, 0.475, 0.2625}, {0.0, 0.29412, 0.58824}, 1e-5);
}

TEST(InputShaper, DampedZvIsTheClassicForm) {
  const double f = 1.3, z = 0.05;
  InputShaper s;
  ASSERT_EQ(design_shaper(ShaperKind::kZv, f, z, 0.05, s), Status::kOk);
  const double K = std::exp(-z * kPi / std::sqrt(1 - z * z));
  expect_shaper(s, {1 / (1 + K), K / (1 + K)}, {0.0, 0.5 / (f * std::sqrt(1 - z * z))}, 1e-12);
}

TEST(InputShaper, ZeroResidualAtTheDesignFrequencyWithDamping) {
  for (ShaperKind type : {ShaperKind::kZv, ShaperKind::kZvd, ShaperKind::kZvdd, ShaperKind::kMzv}) {
    for (double z : {0.0, 0.02, 0.1, 0.3}) {
      InputShaper s;
      ASSERT_EQ(design_shaper(type, 1.7, z, 0.05, s), Status::kOk);
      EXPECT_LT(residual_vibration(s, 1.7, z), 1e-12) << shaper_kind_name(type) << " zeta " << z;
      EXPECT_EQ(validate_shaper(s), Status::kOk);
    }
  }
  // Undamped EI shapers: EI and 3-hump EI hold exactly V_tol at the design frequency, the 2-hump EI
  // has its zero there; the humps of the multi-hump ones never exceed V_tol.
  const struct {
    ShaperKind type;
    double at_design;
  } ei[] = {{ShaperKind::kEi, 0.05}, {ShaperKind::kEi2, 0.0}, {ShaperKind::kEi3, 0.05}};
  for (const auto& e : ei) {
    InputShaper s;
    ASSERT_EQ(design_shaper(e.type, 1.7, 0.0, 0.05, s), Status::kOk);
    EXPECT_NEAR(residual_vibration(s, 1.7, 0.0), e.at_design, 1e-9) << shaper_kind_name(e.type);
    if (e.type != ShaperKind::kEi) {
      double hump = 0.0;
      for (int j = 0; j <= 1000; ++j) hump = std::fmax(hump, residual_vibration(s, 1.2 + j * 1e-3, 0.0));
      EXPECT_NEAR(hump, 0.05, 1e-4) << shaper_kind_name(e.type);
    }
  }
}

// Width of the frequency range around f where the residual stays ≤ 5 %, relative to f.
double insensitivity(const InputShaper& s, double f) {
  double lo = f, hi = f;
  const double step = 1e-4 * f;
  while (lo > 0.2 * f && residual_vibration(s, lo - step, 0.0) <= 0.05) lo -= step;
  while (hi < 3.0 * f && residual_vibration(s, hi + step, 0.0) <= 0.05) hi += step;
  return (hi - lo) / f;
}

TEST(InputShaper, InsensitivityWidthsAtFivePercent) {
  const struct {
    ShaperKind type;
    double width, tol;
  } expected[] = {{ShaperKind::kZv, 0.064, 0.003},
                  {ShaperKind::kZvd, 0.287, 0.01},
                  {ShaperKind::kEi, 0.40, 0.02},
                  {ShaperKind::kEi2, 0.72, 0.03}};
  for (const auto& e : expected) {
    InputShaper s;
    ASSERT_EQ(design_shaper(e.type, 1.7, 0.0, 0.05, s), Status::kOk);
    const double w = insensitivity(s, 1.7);
    std::printf("%s: insensitivity %.3f of f (expected about %.3f)\n", shaper_kind_name(e.type), w, e.width);
    EXPECT_NEAR(w, e.width, e.tol) << shaper_kind_name(e.type);
  }
  InputShaper ei3;
  ASSERT_EQ(design_shaper(ShaperKind::kEi3, 1.7, 0.0, 0.05, ei3), Status::kOk);
  InputShaper ei2;
  ASSERT_EQ(design_shaper(ShaperKind::kEi2, 1.7, 0.0, 0.05, ei2), Status::kOk);
  EXPECT_GT(insensitivity(ei3, 1.7), insensitivity(ei2, 1.7));
}

TEST(InputShaper, PaperMultiModeShaperDigits) {
  InputShaper s;
  ASSERT_EQ(multi_mode_shaper(1.19, 2.21, s), Status::kOk);
  // Eq. (70): A = 0.1575, 0.3425, 0.3425, 0.1575 at t = 0, 0.294, 0.588, 0.882 s.
  expect_shaper(s, {0.1575, 0.3425, 0.3425, 0.1575}, {0.0, 0.294, 0.588, 0.882}, 5e-4);
  for (double f : {1.19, 1.7, 2.21}) EXPECT_LT(residual_vibration(s, f, 0.0), 1e-12) << f;
}

TEST(InputShaper, BandShaperMeetsTheToleranceOnADenseGrid) {
  for (double z : {0.0, 0.03}) {
    InputShaper s;
    BandShaperReport report;
    ASSERT_EQ(band_shaper(1.19, 2.21, z, 0.05, s, &report), Status::kOk);
    EXPECT_EQ(validate_shaper(s), Status::kOk);
    double worst = 0.0;
    for (int j = 0; j <= 2000; ++j) worst = std::fmax(worst, residual_vibration(s, 1.19 + 1.02 * j / 2000, z));
    EXPECT_LE(worst, 0.05 + 1e-6);
    std::printf(
        "band shaper [1.19, 2.21] Hz, zeta %.2f, 5%%: %d impulses, %.4f s (paper's eq. 70: 0.882 s), "
        "worst residual %.4f\n",
        z, s.count, s.duration(), worst);
    EXPECT_LT(s.duration(), 0.882);
    EXPECT_NEAR(s.duration(), 0.80, 0.06);
  }
}

// The bands of issue 23 at 5 %, undamped, against the shortest positive shaper there (the LP over
// positive impulses on a fine time grid: tests/unit/band_shaper_test.cpp recomputes such figures
// with GLPK over a grid of bands): 1.0-4.0 Hz used to take 1.437 s, the user's 0.69-1.94 Hz band
// 2.217 s, and 0.5-5.0 Hz had no shaper at all.
TEST(InputShaper, WideBandsGetTheShortestPositiveShaper) {
  const struct {
    double f_min, f_max, shortest;
  } bands[] = {{1.19, 2.21, 0.806}, {1.0, 4.0, 1.108}, {0.69, 1.94, 1.505}, {0.5, 5.0, 2.321}};
  for (const auto& band : bands) {
    InputShaper s;
    BandShaperReport report;
    ASSERT_EQ(band_shaper(band.f_min, band.f_max, 0.0, 0.05, s, &report), Status::kOk) << band.f_min;
    EXPECT_EQ(validate_shaper(s), Status::kOk);
    double worst = 0.0;
    for (int j = 0; j <= 8000; ++j)
      worst = std::fmax(worst, residual_vibration(s, band.f_min + (band.f_max - band.f_min) * j / 8000, 0.0));
    EXPECT_LE(worst, 0.05);
    EXPECT_NEAR(s.duration() / band.shortest, 1.0, 0.03) << band.f_min << "-" << band.f_max;
    EXPECT_LE(report.lower_bound, s.duration());
    std::printf(
        "band shaper [%.2f, %.2f] Hz (ratio %.1f), 5%%: %d impulses, %.4f s (shortest %.3f s, none "
        "below %.4f s), worst %.4f, %d durations, %d rounds\n",
        band.f_min, band.f_max, band.f_max / band.f_min, s.count, s.duration(), band.shortest, report.lower_bound,
        worst, report.durations, report.iterations);
  }
}

TEST(InputShaper, ConvolutionMultipliesTheResiduals) {
  InputShaper a, b, c;
  ASSERT_EQ(design_shaper(ShaperKind::kZv, 1.2, 0.0, 0.05, a), Status::kOk);
  ASSERT_EQ(design_shaper(ShaperKind::kZvd, 2.2, 0.0, 0.05, b), Status::kOk);
  ASSERT_EQ(convolve_shapers(a, b, c), Status::kOk);
  EXPECT_EQ(validate_shaper(c), Status::kOk);
  EXPECT_NEAR(c.duration(), a.duration() + b.duration(), 1e-12);
  for (double f : {0.7, 1.2, 1.6, 2.2, 3.1})
    EXPECT_NEAR(residual_vibration(c, f, 0.0), residual_vibration(a, f, 0.0) * residual_vibration(b, f, 0.0), 1e-12);
  // ZV * ZV at one frequency merges into ZVD.
  InputShaper zvzv, zvd;
  ASSERT_EQ(convolve_shapers(a, a, zvzv), Status::kOk);
  ASSERT_EQ(design_shaper(ShaperKind::kZvd, 1.2, 0.0, 0.05, zvd), Status::kOk);
  ASSERT_EQ(zvzv.count, 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(zvzv.impulses[i].a, zvd.impulses[i].a, 1e-12);
}

TEST(InputShaper, BadInputIsRefused) {
  InputShaper s;
  EXPECT_EQ(design_shaper(ShaperKind::kZv, -1.0, 0.0, 0.05, s), Status::kInvalidArgument);
  EXPECT_EQ(design_shaper(ShaperKind::kZv, std::nan(""), 0.0, 0.05, s), Status::kNotFinite);
  EXPECT_EQ(design_shaper(ShaperKind::kZvd, 1.0, 1.0, 0.05, s), Status::kInvalidArgument);
  EXPECT_EQ(design_shaper(ShaperKind::kEi, 1.0, 0.0, 0.0, s), Status::kInvalidArgument);
  EXPECT_EQ(multi_mode_shaper(2.0, 1.0, s), Status::kInvalidArgument);
  EXPECT_EQ(multi_mode_shaper(1.0, 6.0, s), Status::kInvalidArgument);  // f_max > 5 f_min: ½ − a < 0
  EXPECT_EQ(band_shaper(1.0, 2.0, 0.0, 1.5, s), Status::kInvalidArgument);
  InputShaper bad;
  bad.count = 2;
  bad.impulses[0] = {0.0, 0.6};
  bad.impulses[1] = {0.2, 0.6};
  EXPECT_EQ(validate_shaper(bad), Status::kInvalidArgument);  // ΣA ≠ 1
  bad.impulses[1] = {0.0, 0.4};
  EXPECT_EQ(validate_shaper(bad), Status::kInvalidArgument);  // times not ascending
  bad.impulses[1] = {0.2, -0.4};
  bad.impulses[0].a = 1.4;
  EXPECT_EQ(validate_shaper(bad), Status::kInvalidArgument);  // negative, not allowed
  EXPECT_EQ(validate_shaper(bad, true), Status::kOk);
}

}  // namespace
}  // namespace cdpr

namespace cdpr {
namespace {

// One list of kinds, one parser: every name reads back as its kind; nothing else is a kind.
TEST(ShaperKinds, NamesRoundTripAndUnknownNamesAreRefused) {
  int count = 0;
  for (ShaperKind k : kShaperKinds) {
    ShaperKind parsed = ShaperKind::kMulti;
    ASSERT_TRUE(parse_shaper_kind(shaper_kind_name(k), parsed)) << shaper_kind_name(k);
    EXPECT_EQ(parsed, k);
    ++count;
  }
  EXPECT_EQ(count, 9);
  ShaperKind k;
  for (const char* bad : {"", "ZV", "zv ", "mult", "multi2", "ei4"}) EXPECT_FALSE(parse_shaper_kind(bad, k)) << bad;
  // multi and band are band designs, not single-mode ones.
  InputShaper s;
  EXPECT_EQ(design_shaper(ShaperKind::kBand, 1.7, 0.0, 0.05, s), Status::kInvalidArgument);
  EXPECT_EQ(design_band_shaper(ShaperKind::kZvd, 1.2, 2.2, 0.0, 0.05, s), Status::kOk);
  InputShaper centre;
  ASSERT_EQ(design_shaper(ShaperKind::kZvd, 1.7, 0.0, 0.05, centre), Status::kOk);
  EXPECT_NEAR(s.duration(), centre.duration(), 1e-15);  // a single-mode kind is designed at the band's centre
}

}  // namespace
}  // namespace cdpr
