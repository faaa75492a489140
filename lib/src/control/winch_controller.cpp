#include "cdpr/control/winch_controller.hpp"

#include <cmath>

namespace cdpr::control {

const char* controller_state_name(ControllerState s) {
  switch (s) {
    case ControllerState::kOff:
      return "off";
    case ControllerState::kBringUp:
      return "bring-up";
    case ControllerState::kHolding:
      return "holding";
    case ControllerState::kMoving:
      return "moving";
    case ControllerState::kStopping:
      return "stopping";
    case ControllerState::kFault:
      return "fault";
    case ControllerState::kShutdown:
      return "shutdown";
  }
  return "?";
}

const char* event_name(EventCode code) {
  switch (code) {
    case EventCode::kNone:
      return "none";
    case EventCode::kStateChanged:
      return "state";
    case EventCode::kMasterStateChanged:
      return "master";
    case EventCode::kFault:
      return "fault";
    case EventCode::kMoveStarted:
      return "move started";
    case EventCode::kMoveRefused:
      return "move refused";
    case EventCode::kMoveCompleted:
      return "move complete";
    case EventCode::kMoveAborted:
      return "move aborted";
    case EventCode::kStopStarted:
      return "stop";
    case EventCode::kQuickStop:
      return "quick stop";
    case EventCode::kFaultReset:
      return "fault reset";
    case EventCode::kShutdown:
      return "shutdown";
    case EventCode::kCommandRefused:
      return "command refused";
  }
  return "?";
}

const char* command_name(Command command) {
  switch (command) {
    case Command::kStart:
      return "start";
    case Command::kSubmit:
      return "move";
    case Command::kStop:
      return "stop";
    case Command::kQuickStop:
      return "quick stop";
    case Command::kReset:
      return "reset";
    case Command::kShutdown:
      return "shutdown";
  }
  return "?";
}

std::uint32_t control_period_us(double rate_hz) {
  const double us = std::round(1e6 / rate_hz);
  return us >= 1.0 && us <= 4294967295.0 ? static_cast<std::uint32_t>(us) : 1u;
}

ControllerConfig make_controller_config(const Robot& robot, double rate_hz, const bus::WinchLimits& limits) {
  ControllerConfig config;
  config.master.drives = robot.n;
  config.master.sync_period_us = control_period_us(rate_hz);
  for (int i = 0; i < robot.n && i < kMaxCables; ++i) {
    config.master.drive[i].winch.params = robot.cables[i].winch;
    config.master.drive[i].winch.limits = limits;
  }
  return config;
}

Status WinchController::init(const Robot& robot, const ControllerConfig& config) {
  state_ = ControllerState::kOff;
  if (robot.n < kMinCables || robot.n > kMaxCables || config.master.drives != robot.n ||
      !(config.start_tolerance >= 0.0))
    return Status::kInvalidArgument;
  for (int i = 0; i < robot.n; ++i)
    if (!same_winch(robot.cables[i].winch, config.master.drive[i].winch.params)) return Status::kWinchMismatch;
  Status st = master_.init(config.master);
  if (st != Status::kOk) return st;
  SetpointLimits limits;
  limits.n = robot.n;
  limits.period = config.master.sync_period_us * 1e-6;
  for (int i = 0; i < robot.n; ++i) limits.cable[i] = config.master.drive[i].winch.limits;
  st = supervisor_.init(limits);
  if (st != Status::kOk) return st;
  robot_ = &robot;
  config_ = config;
  commanded_ = VecN<double>::Zero(robot.n);
  move_pending_ = start_requested_ = stop_requested_ = quick_stop_requested_ = reset_requested_ = shutdown_requested_ =
      false;
  move_cycle_ = 0;
  moves_completed_ = 0;
  return Status::kOk;
}

void WinchController::emit(Event e) {
  e.time_us = now_us_;
  events_.push(e);
}

void WinchController::enter(ControllerState s) {
  if (s == state_) return;
  Event e;
  e.code = EventCode::kStateChanged;
  e.detail = static_cast<std::uint32_t>(state_);
  e.detail2 = static_cast<std::uint32_t>(s);
  emit(e);
  state_ = s;
}

void WinchController::refuse(Command c, Status why) {
  Event e;
  e.code = EventCode::kCommandRefused;
  e.status = why;
  e.detail = static_cast<std::uint32_t>(c);
  emit(e);
}

// ---- commands ------------------------------------------------------------------------------------

// A command the state cannot take now: refused, and said so as an event.
Status WinchController::gate(Command c, bool allowed) {
  if (allowed) return Status::kOk;
  refuse(c, Status::kWrongState);
  return Status::kWrongState;
}

Status WinchController::start() {
  const Status st = gate(Command::kStart, robot_ && state_ == ControllerState::kOff);
  if (st == Status::kOk) start_requested_ = true;
  return st;
}

Status WinchController::submit(const CheckedMove& move) {
  if (!move.accepted()) {
    refuse(Command::kSubmit, Status::kRefused);
    return Status::kRefused;
  }
  Status st = gate(Command::kSubmit, state_ == ControllerState::kHolding && !move_pending_);
  if (st != Status::kOk) return st;
  // Checked against these very limits (and so this period), for this robot's cable count.
  if (move.plan().controlled.n != robot_->n || !same_limits(move.limits(), limits())) {
    refuse(Command::kSubmit, Status::kInvalidArgument);
    return Status::kInvalidArgument;
  }
  pending_ = move.plan();
  pending_start_ = move.report().tensions.start_lengths;
  move_pending_ = true;
  return Status::kOk;
}

Status WinchController::stop_move() {
  const Status st = gate(Command::kStop, state_ == ControllerState::kMoving);
  if (st == Status::kOk) stop_requested_ = true;
  return st;
}

Status WinchController::quick_stop() {
  const Status st = gate(Command::kQuickStop, state_ != ControllerState::kOff && state_ != ControllerState::kShutdown);
  if (st == Status::kOk) quick_stop_requested_ = true;
  return st;
}

Status WinchController::reset_fault() {
  const Status st = gate(Command::kReset, state_ == ControllerState::kFault);
  if (st == Status::kOk) reset_requested_ = true;
  return st;
}

Status WinchController::shutdown() {
  const Status st = gate(Command::kShutdown, state_ != ControllerState::kOff && state_ != ControllerState::kShutdown);
  if (st == Status::kOk) shutdown_requested_ = true;
  return st;
}

// ---- the cycle -----------------------------------------------------------------------------------

void WinchController::fault(Status why, int cable, double value, double limit) {
  master_.quick_stop(static_cast<std::uint32_t>(why));  // every drive, in this step's frames
  Event e;
  e.code = EventCode::kFault;
  e.status = why;
  e.cable = cable;
  e.value = value;
  e.limit = limit;
  e.at = move_time();
  emit(e);
  end_move_by_fault();
}

void WinchController::end_move_by_fault() {
  if (state_ == ControllerState::kMoving || state_ == ControllerState::kStopping) {
    Event e;
    e.code = EventCode::kMoveAborted;
    e.status = Status::kFault;
    e.at = move_time();
    emit(e);
  }
  move_pending_ = false;
  enter(ControllerState::kFault);
}

void WinchController::hold_at_targets() {
  for (int i = 0; i < robot_->n; ++i)
    commanded_[i] = config_.master.drive[i].winch.to_length(master_.drive(i).target_counts);
  supervisor_.reset(commanded_.data());
}

void WinchController::begin_move() {
  move_pending_ = false;
  const int n = robot_->n;
  int worst = -1;
  double distance = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = std::fmax(std::fabs(master_.actual_length(i) - pending_start_[i]),
                               std::fabs(commanded_[i] - pending_start_[i]));
    if (worst < 0 || d > distance) {
      worst = i;
      distance = d;
    }
  }
  Event e;
  e.code = EventCode::kMoveRefused;
  if (!(distance <= config_.start_tolerance)) {
    e.status = Status::kStartMismatch;
    e.cable = worst;
    e.value = distance;
    e.limit = config_.start_tolerance;
    emit(e);
    return;
  }
  Setpoint first;
  Status st = generator_.arm(*robot_, pending_);
  if (st == Status::kOk) st = generator_.process(0.0, first);
  if (st == Status::kOk) st = master_.set_target_lengths(first.lengths.data(), n);
  if (st != Status::kOk) {
    e.status = st;
    emit(e);
    return;
  }
  supervisor_.reset(first.lengths.data());
  commanded_ = first.lengths;
  setpoint_ = first;
  move_cycle_ = 0;
  Event started;
  started.code = EventCode::kMoveStarted;
  started.value = pending_.motion.duration();
  emit(started);
  enter(ControllerState::kMoving);
}

void WinchController::advance_move() {
  ++move_cycle_;
  const double t = move_time();
  Setpoint s;
  Status st = generator_.process(t, s);
  if (st != Status::kOk) {
    fault(st, -1, t, 0.0);
    return;
  }
  LimitViolation v;
  st = supervisor_.check(s.lengths.data(), t, v);
  if (st != Status::kOk) {
    fault(v.status, v.cable, v.value, v.limit);
    return;
  }
  st = master_.set_target_lengths(s.lengths.data(), robot_->n);
  if (st != Status::kOk) {
    fault(st, -1, t, 0.0);
    return;
  }
  commanded_ = s.lengths;
  setpoint_ = s;
  if (s.phase == Phase::kHolding) {
    ++moves_completed_;
    Event e;
    e.code = EventCode::kMoveCompleted;
    e.value = t;
    e.at = t;
    emit(e);
    enter(ControllerState::kHolding);
  }
}

void WinchController::watch_master(bus::MasterState before) {
  const bus::MasterState now = master_.state();
  if (now != before) {
    Event e;
    e.code = EventCode::kMasterStateChanged;
    e.detail = static_cast<std::uint32_t>(before);
    e.detail2 = static_cast<std::uint32_t>(now);
    emit(e);
  }
  if (now != bus::MasterState::kFault) resetting_ = false;
  switch (now) {
    case bus::MasterState::kFault:
      if (state_ != ControllerState::kFault && !resetting_) {
        const bus::Fault& f = master_.fault();
        Event e;
        e.code = EventCode::kFault;
        e.status = Status::kFault;
        e.cable = f.drive;
        e.detail = static_cast<std::uint32_t>(f.cause);
        e.detail2 = f.detail;
        e.at = move_time();
        if (f.cause == bus::FaultCause::kFollowingError && f.drive >= 0 && f.drive < config_.master.drives) {
          // In metres, beside the window it left (what a user changes is in metres).
          const bus::DriveConfig& d = config_.master.drive[f.drive];
          const double per_metre = std::fabs(d.winch.counts_per_metre());
          e.value = f.detail / per_metre;
          e.limit = static_cast<double>(bus::following_window_counts(d, config_.master.sync_period_us)) / per_metre;
        }
        emit(e);
        end_move_by_fault();
      }
      break;
    case bus::MasterState::kOperational:
      if (state_ == ControllerState::kBringUp) {
        hold_at_targets();  // the master enabled the drives with targets = actual positions
        enter(ControllerState::kHolding);
      }
      break;
    case bus::MasterState::kStopped:
      if (state_ != ControllerState::kShutdown) {
        Event e;
        e.code = EventCode::kShutdown;
        emit(e);
        enter(ControllerState::kShutdown);
      }
      break;
    case bus::MasterState::kBooting:
    case bus::MasterState::kConfiguring:
    case bus::MasterState::kEnabling:
      if (state_ == ControllerState::kOff || state_ == ControllerState::kFault) enter(ControllerState::kBringUp);
      break;
    case bus::MasterState::kIdle:
      break;
  }
}

Status WinchController::process(std::uint64_t now_us, const bus::CanFrame* rx, int rx_count, bus::FrameBuffer& tx) {
  if (!robot_) return Status::kWrongState;
  now_us_ = now_us;
  const bool moving = state_ == ControllerState::kMoving || state_ == ControllerState::kStopping;
  // Commands, most urgent first.
  if (shutdown_requested_) {
    shutdown_requested_ = false;
    if (moving) {
      Event e;
      e.code = EventCode::kMoveAborted;
      e.detail = static_cast<std::uint32_t>(Command::kShutdown);
      e.at = move_time();
      emit(e);
    }
    move_pending_ = stop_requested_ = false;
    master_.shutdown();
  } else if (quick_stop_requested_) {
    quick_stop_requested_ = false;
    Event e;
    e.code = EventCode::kQuickStop;
    e.at = move_time();
    emit(e);
    master_.quick_stop(0);
    end_move_by_fault();
  } else if (reset_requested_) {
    reset_requested_ = false;
    if (master_.reset_fault() == Status::kOk) {
      resetting_ = true;
      Event e;
      e.code = EventCode::kFaultReset;
      emit(e);
      enter(ControllerState::kBringUp);
    }
  } else if (start_requested_) {
    start_requested_ = false;
    master_.start();
  }
  if (stop_requested_) {
    stop_requested_ = false;
    if (state_ == ControllerState::kMoving && generator_.stop() == Status::kOk) {
      Event e;
      e.code = EventCode::kStopStarted;
      e.at = move_time();
      e.value = generator_.plan().motion.duration();
      emit(e);
      enter(ControllerState::kStopping);
    }
  }
  if (move_pending_ && state_ == ControllerState::kHolding) {
    begin_move();
  } else if (state_ == ControllerState::kMoving || state_ == ControllerState::kStopping) {
    advance_move();
  }
  const bus::MasterState before = master_.state();
  master_.process(now_us, rx, rx_count, tx);
  watch_master(before);
  return Status::kOk;
}

}  // namespace cdpr::control
