// The control loop's observer over LCM: commands from the listener before each step, and after it the
// cycle's events, the plant (PLANT) and the controller (SETPOINT, DRIVES, BUS) into the telemetry ring,
// then the listener's snapshot. The loops (Simulation, the hardware loop) hand it plain samples and
// know nothing of LCM. No heap, no lock.
#pragma once

#include "cdpr/host/control/control_loop.hpp"
#include "cdpr/host/lcm/command_listener.hpp"
#include "cdpr/host/lcm/telemetry.hpp"

namespace cdpr::host {

class LcmObserver final : public CycleObserver {
 public:
  // Either may be null (no telemetry, no commands); both must outlive the loop's use of this.
  LcmObserver(Telemetry* telemetry, CommandListener* commands) : telemetry_(telemetry), commands_(commands) {}
  void before_process(control::WinchController& controller) override;
  void after_process(const CycleSample& sample) override;
  bool wants_plant(std::uint64_t cycle) const override { return telemetry_ && telemetry_->telemetry_cycle(cycle); }

 private:
  Telemetry* telemetry_;
  CommandListener* commands_;
};

}  // namespace cdpr::host
