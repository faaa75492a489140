#include "cdpr/host/lcm/lcm_observer.hpp"

namespace cdpr::host {

void LcmObserver::before_process(control::WinchController& controller) {
  if (commands_) commands_->deliver(controller);
}

void LcmObserver::after_process(const CycleSample& s) {
  if (telemetry_) {
    const std::uint32_t delivered = commands_ ? commands_->delivered() : 0;
    for (int k = 0; k < s.event_count; ++k) telemetry_->push_event(s.events[k], delivered);
    if (s.plant) {
      const PlantSample& p = *s.plant;
      cdpr::plant_t pm{};
      pm.utime = static_cast<std::int64_t>(s.now_us);
      for (int k = 0; k < 6; ++k) {
        pm.pose[k] = p.pose[k];
        pm.twist[k] = p.twist[k];
      }
      pm.n = static_cast<std::int8_t>(p.n);
      for (int i = 0; i < p.n; ++i) {
        pm.tensions[i] = p.tensions[i];
        pm.stretch[i] = p.stretch[i];
        pm.slack[i] = p.slack[i];
      }
      pm.slack_events = p.slack_events;
      pm.energy = p.energy;
      telemetry_->push_plant(pm);
    }
    telemetry_->after_process(s.now_us, *s.controller, s.cycle, s.late_cycles);
  }
  if (commands_) commands_->observe(s.now_us, *s.controller);
}

}  // namespace cdpr::host
