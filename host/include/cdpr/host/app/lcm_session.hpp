// A program's telemetry and commands over LCM for one run: the publisher (LCM and/or the log), the
// command listener (unless --no-lcm), the plans published first, and the observer the control loop
// hands its samples to.
#pragma once

#include <atomic>
#include <memory>

#include "cdpr/host/app/run_setup.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/lcm_observer.hpp"
#include "cdpr/host/lcm/telemetry.hpp"
#include "cdpr/host/lcm/telemetry_options.hpp"

namespace cdpr::host {

class LcmSession {
 public:
  LcmSession() = default;
  ~LcmSession() { stop(); }
  LcmSession(const LcmSession&) = delete;
  LcmSession& operator=(const LcmSession&) = delete;
  // `tc`: the program's part of the configuration (block_when_full, bus_load); the options and the
  // setup fill the rest. Publishes the setup's plans and waits until they are out.
  Error start(const RunSetup& setup, const TelemetryOptions& options, bool quiet, TelemetryConfig tc);
  void stop();
  CycleObserver* observer() { return observer_.get(); }
  bool commands() const { return commands_; }
  // Set when a SHUTDOWN came while the drives were never enabled (null without commands).
  const std::atomic<bool>* shutdown_while_off() const { return commands_ ? &listener_.shutdown_while_off() : nullptr; }
  Telemetry& telemetry() { return telemetry_; }
  // Moves submitted by command (0 without commands).
  std::uint64_t commands_submitted() const { return commands_ ? listener_.submitted() : 0; }
  // (The control thread) the move a command submitted last and its law: null without commands or
  // before the first.
  const control::CheckedMove* last_command_move() const { return commands_ ? listener_.last_submitted() : nullptr; }
  LawKind last_command_law() const { return listener_.last_submitted_law(); }

 private:
  Telemetry telemetry_;
  CommandListener listener_;
  bool commands_ = false, listening_ = false, started_ = false;
  std::unique_ptr<LcmObserver> observer_;
};

}  // namespace cdpr::host
