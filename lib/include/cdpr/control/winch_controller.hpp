// The control cycle as one component: the CiA 402 drive master, the setpoint generator and the
// winch-limit supervisor, one process() per SYNC period with the time passed in (CANopenNode style):
//   process(now, received frames) → frames to send, events.
// Nothing in it reads a clock, allocates, throws or prints. winch-controller (real drives or
// simulated ones), the host simulation and the tests all run this same cycle.
//
// States: off → bring-up (boot, SDO configuration, enable) → holding ⇄ moving (→ stopping) → holding;
// any fault → fault (every drive quick-stopped in that step) → reset → bring-up; shutdown → shutdown.
//
// Commands are taken between steps and act in the next one: start(), submit() a move that
// check_move() accepted (planning and the dry run take milliseconds and never run inside the
// cycle), stop_move() (a shaped, decelerating stop along the path: the stop is filtered by the same
// shaper as the move, so it excites the modes as little as the move did), quick_stop() (the drives'
// own quick stop, latched as a fault), reset_fault(), shutdown(). A move starts only from holding and
// only when the drives' actual and commanded lengths are within `start_tolerance` of the plan's
// start lengths (the target steps to the plan's start, by at most that much).
//
// Supervision in every step: each setpoint's speed and acceleration against the winch limits
// (SetpointSupervisor, the same check check_move() ran before motion), the generator's health, and the
// master's own (following error, EMCY, statusword, heartbeats, TPDOs, bus-off). On any fault every
// drive is quick-stopped in that same step, the move is aborted and both are reported as events.
#pragma once

#include <cstdint>

#include "cdpr/bus/drive_master.hpp"
#include "cdpr/control/event.hpp"
#include "cdpr/control/move_check.hpp"
#include "cdpr/control/setpoint_supervisor.hpp"
#include "cdpr/motion/setpoint_generator.hpp"

namespace cdpr::control {

enum class ControllerState : std::uint8_t { kOff, kBringUp, kHolding, kMoving, kStopping, kFault, kShutdown };
const char* controller_state_name(ControllerState s);

struct ControllerConfig {
  bus::MasterConfig master;         // the drives (winch maps and limits), SYNC period = control period
  double start_tolerance = 0.5e-3;  // m, actual and commanded lengths vs a move's start lengths
};

// The control (SYNC) period of a rate: 1e6 / rate_hz rounded to the nearest microsecond (600 Hz:
// 1667 us), at least 1. Every program and test takes its period from here.
std::uint32_t control_period_us(double rate_hz);

// The one configuration of the drives from the robot: one drive per cable with the cable's winch (the
// map the setpoint generator quantises with) and `limits`, the SYNC period of `rate_hz`.
ControllerConfig make_controller_config(const Robot& robot, double rate_hz, const bus::WinchLimits& limits);

class WinchController {
 public:
  // `robot` must outlive the controller. kInvalidArgument when the master configuration is invalid,
  // its drive count is not the robot's cable count, or the limits are not positive; kWinchMismatch
  // when a drive's winch parameters are not its cable's (the generator quantises the setpoints with
  // the robot's, the master sends them with its own: they must be one).
  Status init(const Robot& robot, const ControllerConfig& config);

  // The limits and period a move is checked against (check_move(robot, limits(), plan, move)).
  const SetpointLimits& limits() const { return supervisor_.limits(); }
  double period() const { return supervisor_.limits().period; }

  // Commands. kWrongState when the state cannot take them now; a refusal is also an event.
  Status start();
  // kRefused unless accepted; kWrongState unless holding with nothing pending; kInvalidArgument when
  // it was checked against other limits than limits().
  Status submit(const CheckedMove& move);
  Status stop_move();
  Status quick_stop();
  Status reset_fault();
  Status shutdown();

  // One cycle: `rx` the frames received since the last step, `tx` gets the frames to send.
  Status process(std::uint64_t now_us, const bus::CanFrame* rx, int rx_count, bus::FrameBuffer& tx);

  ControllerState state() const { return state_; }
  bool move_pending() const { return move_pending_; }  // submitted, starts (or is refused) next step
  const bus::DriveMaster& master() const { return master_; }
  const VecN<double>& commanded_lengths() const { return commanded_; }  // what the drives are told
  const Setpoint& setpoint() const { return setpoint_; }                // the last one streamed (moving, stopping)
  double move_time() const { return static_cast<double>(move_cycle_) * period(); }
  std::uint32_t moves_completed() const { return moves_completed_; }
  const StepPeaks& peaks() const { return supervisor_.peaks(); }  // of the current (or last) move

  bool pop_event(Event& e) { return events_.pop(e); }
  std::uint32_t dropped_events() const { return events_.dropped(); }

 private:
  void enter(ControllerState s);
  void emit(Event e);
  void refuse(Command c, Status why);
  Status gate(Command c, bool allowed);
  void fault(Status why, int cable, double value, double limit);
  void begin_move();
  void advance_move();
  void end_move_by_fault();
  void watch_master(bus::MasterState before);
  void hold_at_targets();

  const Robot* robot_ = nullptr;
  ControllerConfig config_;
  bus::DriveMaster master_;
  SetpointGenerator generator_;
  SetpointSupervisor supervisor_;
  EventQueue events_;
  ControllerState state_ = ControllerState::kOff;
  std::uint64_t now_us_ = 0;

  Plan pending_;  // a submitted move, started in the next step
  VecN<double> pending_start_;
  bool move_pending_ = false;
  bool start_requested_ = false, stop_requested_ = false, quick_stop_requested_ = false, reset_requested_ = false,
       shutdown_requested_ = false;
  bool resetting_ = false;  // reset sent: the master's fault is the old one until it leaves kFault

  long move_cycle_ = 0;  // the trajectory clock: one setpoint per step
  Setpoint setpoint_;
  VecN<double> commanded_;
  std::uint32_t moves_completed_ = 0;
};

}  // namespace cdpr::control
