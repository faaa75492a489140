// A latency record of the control cycle, as cyclictest reports one: every sample (a cycle's wake-up
// latency, or its step time) into a fixed histogram of 1 us bins, with min, mean, max exact and the
// percentiles (p99, p99.9) from the bins. Fixed arrays, no heap, O(1) per sample; the summary walks
// the bins once (bounded: kBins). Samples beyond the last bin are counted in an overflow bin: a
// percentile that falls there is reported as the exact maximum, never as a number it cannot be.
#pragma once

#include <cstdint>

namespace cdpr::control {

struct LatencySummary {
  std::uint64_t count = 0;
  double min_us = 0.0, mean_us = 0.0, p99_us = 0.0, p999_us = 0.0, max_us = 0.0;
  std::uint64_t overflow = 0;  // samples beyond the histogram's range (their exact values: max only)
};

class LatencyHistogram {
 public:
  static constexpr int kBins = 10000;  // 1 us each: 0 .. 10 ms

  void add(std::int64_t ns) {
    if (ns < 0) ns = 0;  // a wake before the target time cannot happen with TIMER_ABSTIME; a clock step
    const std::int64_t us = ns / 1000;
    if (us < kBins)
      ++bins_[us];
    else
      ++overflow_;
    if (count_ == 0 || ns < min_ns_) min_ns_ = ns;
    if (ns > max_ns_) max_ns_ = ns;
    sum_ns_ += static_cast<double>(ns);
    ++count_;
  }

  std::uint64_t count() const { return count_; }

  LatencySummary summary() const {
    LatencySummary s;
    s.count = count_;
    s.overflow = overflow_;
    if (count_ == 0) return s;
    s.min_us = static_cast<double>(min_ns_) * 1e-3;
    s.max_us = static_cast<double>(max_ns_) * 1e-3;
    s.mean_us = sum_ns_ / static_cast<double>(count_) * 1e-3;
    s.p99_us = percentile(0.99, s.max_us);
    s.p999_us = percentile(0.999, s.max_us);
    return s;
  }

 private:
  // The upper edge of the bin holding the q-quantile (at most the maximum).
  double percentile(double q, double max_us) const {
    const double rank = q * static_cast<double>(count_);
    std::uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (static_cast<double>(seen) >= rank) {
        const double edge = static_cast<double>(b + 1);
        return edge < max_us ? edge : max_us;
      }
    }
    return max_us;  // in the overflow bin
  }

  std::uint64_t bins_[kBins] = {};  // 64-bit: years of cycles at 4 kHz in one bin
  std::uint64_t overflow_ = 0, count_ = 0;
  std::int64_t min_ns_ = 0, max_ns_ = 0;
  double sum_ns_ = 0.0;
};

// The cycle's two records: wake-up latency (when the cycle woke against its absolute target time)
// and step time (from waking to going to sleep again: the cycle's own work).
struct CycleLatency {
  LatencyHistogram wake, step;
};

}  // namespace cdpr::control
