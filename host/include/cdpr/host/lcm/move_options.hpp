// The options that shape every move a program plans (cdpr-sim, winch-controller), declared once:
// --law, --shaper, --tolerance, --damping, --T, --alpha, --jerk-time. They fill MoveDefaults, the one request
// builder the programs and the LCM listener share.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cdpr/host/control/move_defaults.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"
#include "cdpr/host/lcm/telemetry.hpp"

namespace cdpr::host {

struct MoveOptions {
  std::string law = "is", shaper = "multi";
  double T = 1.5, alpha = 0.2, tolerance = 0.05, damping = 0.0, jerk_time = 0.0;

  // Into the programs' MoveDefaults (the options are checked by CLI11 already).
  void apply(MoveDefaults& d) const {
    parse_law_kind(law.c_str(), d.law);
    parse_shaper_kind(shaper.c_str(), d.shaper);
    d.T = T;
    d.alpha = alpha;
    d.tolerance = tolerance;
    d.damping = damping;
    d.jerk_time = jerk_time;
  }
};

inline void add_move_options(CLI::App& app, MoveOptions& o) {
  std::vector<std::string> laws;
  std::string help;
  for (LawKind k : kLawKinds) {
    laws.push_back(law_kind_name(k));
    help += std::string(help.empty() ? "" : ", ") + law_kind_name(k) + " (" + law_kind_title(k) + ")";
  }
  app.add_option("--law", o.law, help)->check(CLI::IsMember(laws))->capture_default_str();
  std::vector<std::string> kinds;
  for (ShaperKind k : kShaperKinds) kinds.push_back(shaper_kind_name(k));
  app.add_option("--shaper", o.shaper, "shaper kind")->check(CLI::IsMember(kinds))->capture_default_str();
  app.add_option("--tolerance", o.tolerance, "residual tolerance of the band and EI shapers")
      ->check(finite_range(bounds::kMinTolerance, bounds::kMaxTolerance))
      ->capture_default_str();
  app.add_option("--damping", o.damping, "damping ratio the shapers are designed for (as cdpr plan --damping)")
      ->check(finite_range(0.0, bounds::kMaxDamping))
      ->capture_default_str();
  app.add_option("--T", o.T, "trapezoid duration of each move (s)")
      ->check(finite_range(bounds::kMinT, bounds::kMaxT))
      ->capture_default_str();
  app.add_option("--alpha", o.alpha, "trapezoid acceleration fraction (0, 0.5]")
      ->check(finite_range(bounds::kMinAlpha, bounds::kMaxAlpha))
      ->capture_default_str();
  app.add_option(
         "--jerk-time", o.jerk_time,
         "jerk-limited base law: each acceleration step becomes a ramp of this length (s; 1/f nulls the ringing at f)")
      ->check(finite_range(0.0, bounds::kMaxJerkTime))
      ->capture_default_str();
}

}  // namespace cdpr::host
