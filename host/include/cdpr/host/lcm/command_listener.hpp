// Commands over LCM (the COMMAND channel): a goal with its law and shaper options, stop, quick stop,
// reset, shutdown. A goal is validated, planned from where the winches are and checked
// (check_move) in this listener's own thread, never in the cycle; the verdict is published (PLAN,
// and an EVENTS message when refused, naming the reason) and an accepted move goes to the control
// thread through a one-slot mailbox. A malformed message is refused with an event; nothing moves.
//
// The control thread calls observe() after each step (a seqlock snapshot of what the planner needs:
// state, commanded lengths, the last pose) and deliver() before each step; neither locks or
// allocates.
#pragma once

#include <cmath>

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "cdpr/control/winch_controller.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/command_t.hpp"
#include "cdpr/host/lcm/telemetry.hpp"

namespace cdpr::host {

// How a program plans its goals, whether they come from its options or over LCM: one request for
// both, so a goal sent as a command is planned exactly as the same goal given on the command line.
struct MoveDefaults {
  LawKind law = LawKind::kShaped;
  ShaperKind shaper = ShaperKind::kMulti;
  double T = 1.5, alpha = 0.2;
  double jerk_time = 0.0;  // s: a jerk-limited base law (0: the trapezoid)
  double tolerance = 0.05; // residual tolerance of the band and EI shapers
  double min_tension = 1.0, hold_time = 2.0;
  double control_period = 1e-3;
  AngleLaw frequency_angle_law = AngleLaw::kHoldMean;  // the authors' sampling (Section VI)
  CableElasticity elasticity;  // the cables the tension prediction assumes (the plant's, from the robot file)

  MoveRequest request(const Vec6<double>& from, const Vec6<double>& to, const CoordinateSplit& controlled) const {
    MoveRequest req;
    req.from = from;
    req.to = to;
    req.controlled = controlled;
    req.kind = law;
    req.shaper = shaper;
    req.T = T;
    req.alpha = alpha;
    req.jerk_time = jerk_time;
    req.v_tol = tolerance;
    req.min_tension = min_tension;
    req.hold_time = hold_time;
    req.control_period = control_period;
    req.frequency_angle_law = frequency_angle_law;
    req.elasticity = elasticity;
    return req;
  }
};

// A COMMAND message's bytes → the command, and for a goal its request (the defaults with the message's
// law, shaper, T, alpha). kInvalidArgument / kNotFinite with `why` for a malformed message, an unknown
// command, law or shaper, a goal that is not finite. No planning (and no state): the listener does
// that next; the LCM fuzzer calls this alone.
Status decode_command(const void* data, int size, int cables, const MoveDefaults& defaults, cdpr::command_t& cmd,
                      MoveRequest& req, std::string& why);

class CommandListener {
 public:
  CommandListener() = default;
  ~CommandListener();
  CommandListener(const CommandListener&) = delete;
  CommandListener& operator=(const CommandListener&) = delete;

  // Subscribes to prefix + COMMAND on the telemetry's LCM and starts handling (its own thread).
  bool start(Telemetry& telemetry, const Robot& robot, const control::StepLimits& limits, const MoveDefaults& defaults,
             std::string& error);
  void stop();

  // ---- the control thread ----------------------------------------------------------------------------
  void observe(std::uint64_t utime, const control::WinchController& c);
  void deliver(control::WinchController& c);

  std::uint64_t received() const { return received_.load(); }
  std::uint64_t refused() const { return refused_.load(); }
  std::uint64_t submitted() const { return submitted_.load(); }

 private:
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void refuse(std::uint64_t utime, const std::string& why, Status status);
  void run();

  // What the planner needs from the cycle, written by observe() under a sequence counter.
  struct Snapshot {
    std::uint64_t utime = 0;
    control::ControllerState state = control::ControllerState::kOff;
    bool pending = false;
    int n = 0;
    double lengths[kMaxCables] = {};
    double pose[6] = {};
  };
  Snapshot read_snapshot() const;

  Telemetry* telemetry_ = nullptr;
  const Robot* robot_ = nullptr;
  control::StepLimits limits_;
  MoveDefaults defaults_;
  lcm::Subscription* subscription_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> received_{0}, refused_{0}, submitted_{0};

  alignas(64) std::atomic<std::uint32_t> sequence_{0};
  Snapshot snapshot_;
  Vec6<double> last_pose_ = Vec6<double>::Zero();  // (control thread) the last streamed pose

  // The mailbox: 0 empty, 1 a move waiting; the command slot: 0 none, else command_t's code.
  std::atomic<int> mailbox_{0};
  control::CheckedMove move_;
  std::atomic<int> command_{0};
};

}  // namespace cdpr::host
