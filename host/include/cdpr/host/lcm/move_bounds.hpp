// The bounds every number of a move is held to, from the wire (COMMAND) or a command line, before
// it is used: finite and in range, each refusal naming the bound. They keep one goal from hanging
// a planner (T = 1e9 would be a dry run of 1e12 periods) or overflowing a conversion.
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

namespace cdpr::host {
namespace bounds {
inline constexpr double kMinT = 0.05, kMaxT = 60.0;         // s, the trapezoid's duration
inline constexpr double kMinAlpha = 1e-6, kMaxAlpha = 0.5;  // the acceleration fraction
inline constexpr double kMaxJerkTime = 10.0;                // s
inline constexpr double kMinTolerance = 1e-6, kMaxTolerance = 0.99;
inline constexpr double kMaxDamping = 0.9;        // the damping ratio a shaper is designed for (as cdpr tune)
inline constexpr double kMaxCoordinate = 1000.0;  // m or rad: beyond any robot
// The dry run's periods (motion, shaper and hold at the control rate): 100 s at 1 kHz.
inline constexpr double kMaxDryRunSteps = 100000.0;
inline constexpr double kMaxDuration = 1e7;  // s: --duration (115 days)
}  // namespace bounds

// A CLI11 check: a finite number in [lo, hi] (CLI::Range lets NaN through).
inline CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0') return "'" + s + "' is not a number";
        if (!std::isfinite(v)) return "'" + s + "' is not a finite number";
        if (v < lo || v > hi)
          return s + " is outside [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
        return "";
      },
      "FINITE in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

}  // namespace cdpr::host
