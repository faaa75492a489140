// The cycle's latency record (control::LatencyHistogram): min, mean and max exact, p99 and p99.9 the
// upper edge of their 1 us bin, a sample beyond the range counted and reported as the maximum.
#include <gtest/gtest.h>

#include "cdpr/control/latency_histogram.hpp"

namespace cdpr::control {
namespace {

TEST(LatencyHistogram, EmptyIsAllZero) {
  const LatencyHistogram h;
  const LatencySummary s = h.summary();
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.max_us, 0.0);
  EXPECT_EQ(s.p99_us, 0.0);
}

TEST(LatencyHistogram, PercentilesFromTheBins) {
  LatencyHistogram h;
  // 1000 samples: 989 at 10.5 us, 10 at 200.2 us, 1 at 3000.7 us.
  for (int k = 0; k < 989; ++k) h.add(10500);
  for (int k = 0; k < 10; ++k) h.add(200200);
  h.add(3000700);
  const LatencySummary s = h.summary();
  EXPECT_EQ(s.count, 1000u);
  EXPECT_DOUBLE_EQ(s.min_us, 10.5);
  EXPECT_DOUBLE_EQ(s.max_us, 3000.7);
  EXPECT_NEAR(s.mean_us, (989 * 10.5 + 10 * 200.2 + 3000.7) / 1000, 1e-9);
  EXPECT_DOUBLE_EQ(s.p99_us, 201.0);   // the 990th sample is in the 200 us bin: its upper edge
  EXPECT_DOUBLE_EQ(s.p999_us, 201.0);  // the 999th too
  EXPECT_EQ(s.overflow, 0u);
}

TEST(LatencyHistogram, BeyondTheRangeIsTheMaximumNeverAnEdge) {
  LatencyHistogram h;
  for (int k = 0; k < 10; ++k) h.add(5000);
  for (int k = 0; k < 990; ++k) h.add(25000000);  // 25 ms: beyond the 10 ms bins
  const LatencySummary s = h.summary();
  EXPECT_EQ(s.overflow, 990u);
  EXPECT_DOUBLE_EQ(s.p99_us, 25000.0);
  EXPECT_DOUBLE_EQ(s.max_us, 25000.0);
  EXPECT_DOUBLE_EQ(s.min_us, 5.0);
}

TEST(LatencyHistogram, APercentileIsNeverAboveTheMaximum) {
  LatencyHistogram h;
  h.add(7200);  // 7.2 us: its bin's edge is 8 us, the maximum 7.2
  const LatencySummary s = h.summary();
  EXPECT_DOUBLE_EQ(s.p99_us, 7.2);
  EXPECT_DOUBLE_EQ(s.p999_us, 7.2);
}

}  // namespace
}  // namespace cdpr::control
