// The LCM options of every program that publishes telemetry (cdpr-sim, winch-controller), declared
// once: --lcm-url, --no-lcm, --prefix, --log, --telemetry-rate, --csv, and how commands over LCM are
// authenticated: --command-key FILE (repeatable), --identity FILE, --insecure-commands (winch-controller takes no
// command without one of them; a simulation without a key defaults to insecure).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cdpr/host/lcm/move_bounds.hpp"
#include "cdpr/host/lcm/telemetry.hpp"

namespace cdpr::host {

struct TelemetryOptions {
  std::string url = kDefaultLcmUrl;
  std::string prefix;
  std::string log_path;
  std::string csv_path;
  bool no_lcm = false;
  bool overwrite = false;  // --overwrite: replace an existing --log / --csv
  double rate_hz = 100.0;
  std::vector<std::string> command_keys;
  std::string identity_path, operators_path, audit_path;
  bool insecure_commands = false;
  bool simulation = false;  // no key: insecure (cdpr-sim)

  static TelemetryOptions for_simulation() {
    TelemetryOptions o;
    o.simulation = true;
    return o;
  }

  // The parts of a TelemetryConfig these options decide.
  void apply(TelemetryConfig& tc) const {
    tc.url = no_lcm ? "" : url;
    tc.prefix = prefix;
    tc.log_path = log_path;
    tc.csv_path = csv_path;
    tc.overwrite = overwrite;
    tc.telemetry_rate_hz = rate_hz;
    tc.command_keys = command_keys;
    tc.identity_path = identity_path;
    tc.operators_path = operators_path;
    tc.audit_path = audit_path;
    tc.insecure_commands = insecure_commands;
    tc.insecure_without_key = simulation;
  }
};

// `log_help`: what the log holds and how it is stamped; `rate_help`: which channels the rate sets.
inline void add_telemetry_options(CLI::App& app, TelemetryOptions& o, const char* log_help, const char* rate_help) {
  app.add_option("--lcm-url", o.url, "LCM URL for telemetry and commands")->capture_default_str();
  app.add_flag("--no-lcm", o.no_lcm, "no LCM: no telemetry, no commands (the log, if any, is still written)");
  app.add_option("--prefix", o.prefix, "LCM channel prefix")->capture_default_str();
  app.add_option("--log", o.log_path, log_help);
  app.add_option("--telemetry-rate", o.rate_hz, rate_help)->check(finite_range(1.0, 4000.0))->capture_default_str();
  app.add_option("--csv", o.csv_path,
                 "write the drives as CSV at the telemetry rate (commanded length, target and actual counts, following "
                 "error, per cable; --telemetry-rate equal to --rate: every cycle)");
  app.add_flag("--overwrite", o.overwrite,
               "replace an existing --log or --csv (without it an existing file is refused: never the previous run's "
               "lost)");
  auto* key =
      app.add_option("--command-key", o.command_keys,
                     "take LCM commands signed with this key (cdpr keygen --out FILE; repeat for more senders)");
  auto* insecure =
      app.add_flag("--insecure-commands", o.insecure_commands,
                   o.simulation ? "take unauthenticated LCM commands (the default without --command-key)"
                                : "take unauthenticated LCM commands: anyone who reaches the LCM port moves the robot");
  auto* operators = app.add_option("--operators", o.operators_path,
                                   "who may command, and what each may do (a YAML list of {key: FILE, may: [move, "
                                   "reset, shutdown, enable]}; stop always); reloaded on SIGHUP with the --command-key "
                                   "files (a key gone is revoked)");
  key->excludes(insecure);
  operators->excludes(insecure);
  app.add_option("--audit", o.audit_path,
                 "record every command (who, what, when, taken or refused and why) in this file too (rotated at 4 "
                 "MiB, 4 kept); always in the journal");
  app.add_option("--identity", o.identity_path,
                 "the program's identity (cdpr keygen --controller --out FILE): signs NONCE, EVENTS and PLAN, and "
                 "commands are bound to it; operators pin its FILE.pub (cdpr-command --controller). Without it: a new "
                 "one at every start");
}

}  // namespace cdpr::host
