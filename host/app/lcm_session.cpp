#include "cdpr/host/app/lcm_session.hpp"

namespace cdpr::host {

Error LcmSession::start(const RunSetup& setup, const TelemetryOptions& options, bool quiet, TelemetryConfig tc) {
  options.apply(tc);
  tc.print_events = !quiet;
  tc.control_period = setup.period();
  tc.controlled = setup.controlled;
  if (Error e = telemetry_.start(tc, setup.robot())) return make_error(e.status, e.message + " (or --no-lcm)");
  started_ = true;
  commands_ = !options.no_lcm;
  if (commands_) {
    if (Error e = listener_.start(telemetry_, setup.robot(), setup.limits, setup.defaults)) return e;
    listening_ = true;
  }
  observer_ = std::make_unique<LcmObserver>(&telemetry_, commands_ ? &listener_ : nullptr);
  for (const auto& m : setup.moves) telemetry_.publish_plan(m->record);
  telemetry_.flush();  // the plans come first in the log, whatever the threads do
  return Error::ok();
}

void LcmSession::stop() {
  if (listening_) listener_.stop();
  listening_ = false;
  if (started_) telemetry_.stop();  // every event printed and published before the summary
  started_ = false;
}

}  // namespace cdpr::host
