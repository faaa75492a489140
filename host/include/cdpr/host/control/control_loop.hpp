// What a program's control loop hands out, with no knowledge of who listens (telemetry, commands):
// one plain sample per cycle to a CycleObserver. host/lcm adapts it to LCM (cdpr::host::LcmObserver);
// the loops themselves (host/sim's Simulation, host/app's BusLoop) know no LCM.
#pragma once

#include <cstdint>

#include "cdpr/capacity.hpp"
#include "cdpr/control/winch_controller.hpp"

namespace cdpr::host {

// The simulated plant at the end of a cycle (absent on real hardware).
struct PlantSample {
  int n = 0;
  Vec6<double> pose = Vec6<double>::Zero(), twist = Vec6<double>::Zero();
  double tensions[kMaxCables] = {};  // N
  double stretch[kMaxCables] = {};   // m: cable length minus its unstretched length
  bool slack[kMaxCables] = {};
  int slack_events = 0;
  double energy = 0.0;  // J
};

struct CycleSample {
  std::uint64_t now_us = 0;       // the cycle's clock
  std::uint64_t cycle = 0;        // cycles before this one
  std::uint64_t late_cycles = 0;  // real time: cycles that started late so far
  const control::WinchController* controller = nullptr;
  const control::Event* events = nullptr;  // popped from the controller in this cycle
  int event_count = 0;
  const PlantSample* plant = nullptr;  // null: no plant, or not wanted this cycle
};

// The controller's events of one period, popped once after the bus cycle, and the sample of that
// period they go out in (the one way both loops build it).
class PeriodEvents {
 public:
  void collect(control::WinchController& controller) {
    count_ = 0;
    control::Event e;
    while (count_ < kEvents && controller.pop_event(e)) events_[count_++] = e;
  }
  int count() const { return count_; }
  const control::Event& operator[](int k) const { return events_[k]; }
  // The sample without the plant (a loop with one adds it).
  CycleSample sample(std::uint64_t now_us, std::uint64_t cycle, std::uint64_t late_cycles,
                     const control::WinchController& controller) const {
    CycleSample s;
    s.now_us = now_us;
    s.cycle = cycle;
    s.late_cycles = late_cycles;
    s.controller = &controller;
    s.events = events_;
    s.event_count = count_;
    return s;
  }

 private:
  static constexpr int kEvents = control::kEventCapacity;
  control::Event events_[kEvents];
  int count_ = 0;
};

class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  // Before the step (commands reach the controller here). Neither call may allocate or block long.
  virtual void before_process(control::WinchController& controller) = 0;
  virtual void after_process(const CycleSample& sample) = 0;
  // Whether this cycle's sample should carry the plant (it costs the plant's energy).
  virtual bool wants_plant(std::uint64_t cycle) const = 0;
};

// One period of a program: the bus cycle (host/can/bus_cycle.hpp) and whatever is behind the port.
class ControlLoop {
 public:
  virtual ~ControlLoop() = default;
  // kOk, or why the run cannot go on (the plant left the workspace). `late_cycles`: the real-time
  // clock's count so far, for the sample (0 for a simulated clock).
  virtual Status process(std::uint64_t now_us, std::uint64_t late_cycles) = 0;
  virtual control::WinchController& controller() = 0;
  // The events of the last cycle.
  virtual int event_count() const = 0;
  virtual const control::Event& event(int k) const = 0;
  virtual void set_observer(CycleObserver* observer) = 0;
};

}  // namespace cdpr::host
