// Commands over LCM (the COMMAND channel): a goal with its law and shaper options, stop, quick stop,
// reset, shutdown, enable (the drives are brought up and enabled only by it, or by the program's
// --enable-on-start: never by a (re)start of the program itself).
//
// Trust: every datagram is checked before anything else by the auth::Verifier (size first: more
// than kMaxCommandBytes is dropped unread; then sender, MAC over the channel and the encoding,
// nonce, counter), unless the program runs insecure (--insecure-commands; cdpr-sim without a key).
// A listener with no key and not insecure takes nothing (each datagram refused as an unknown
// sender). The nonce is fresh every second and at start, published on NONCE by this listener.
//
// The stop path: STOP, QUICK_STOP, SHUTDOWN (and RESET) are latched bits, never overwritten by
// another command and never behind planning; the control thread reads them before every step
// (deliver), a stop before anything else (a move waiting is dropped then). The LCM thread never
// plans: a goal goes to a planning worker (bounded: T, alpha, jerk time, tolerance, the goal within
// the robot's reach, the dry run's period count; each bound named in the refusal); a goal arriving
// while another is planned or waits for the cycle is refused as busy. A stop that arrives during
// planning makes its result stale (dropped, said so).
//
// Refusals are events (EVENTS, code 100) naming the check, rate-limited (10 a second; the rest
// counted and reported once a second); text from the wire is echoed truncated and escaped.
//
// The control thread calls observe() after each step (a seqlock snapshot of what the planner needs:
// state, commanded lengths, the last pose) and deliver() before each step; neither locks or
// allocates.
#pragma once

#include <cmath>

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "cdpr/control/winch_controller.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/command_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/control/move_defaults.hpp"
#include "cdpr/host/lcm/audit_log.hpp"
#include "cdpr/host/lcm/command_decode.hpp"
#include "cdpr/host/lcm/command_answer.hpp"
#include "cdpr/host/lcm/telemetry.hpp"

namespace cdpr::host {

// How commands are authenticated (before CommandListener::start).
struct CommandSecurity {
  bool insecure = false;        // unauthenticated commands are taken (--insecure-commands)
  std::vector<auth::Key> keys;  // --command-key: the senders whose commands are taken
  bool takes_commands() const { return insecure || !keys.empty(); }
  // One line for the start and every summary: "commands: authenticated (1 key)", "commands:
  // INSECURE (--insecure-commands: anyone who reaches the LCM port moves the robot)", or "commands
  // over LCM: none (no --command-key)".
  std::string describe() const;
};

class CommandListener {
 public:
  CommandListener() = default;
  ~CommandListener();
  CommandListener(const CommandListener&) = delete;
  CommandListener& operator=(const CommandListener&) = delete;

  // Before start(): how commands are authenticated (default: none is taken).
  // Without it, start() takes the telemetry's configuration (--command-key, --insecure-commands).
  void set_security(const CommandSecurity& security) {
    security_ = security;
    security_set_ = true;
  }
  const CommandSecurity& security() const { return security_; }

  // Subscribes to prefix + COMMAND on the telemetry's LCM and starts handling (its own thread) and
  // planning (a worker).
  // An Error when there is no LCM, the key cannot be read or the subscription fails.
  Error start(Telemetry& telemetry, const Robot& robot, const control::SetpointLimits& limits,
              const MoveDefaults& defaults);
  // Ends both threads (planning is bounded: at most one dry run of kMaxDryRunSteps).
  void stop();

  // ---- the control thread ----------------------------------------------------------------------------
  void observe(std::uint64_t utime, const control::WinchController& c);
  void deliver(control::WinchController& c);
  // (The control thread) the last command serial deliver() took: the step's events answer commands
  // up to it (Telemetry::push_event, AnswerBook).
  std::uint32_t delivered() const { return delivered_; }

  // (The control thread) the move deliver() submitted last and its law, for the program's own record
  // of the moves that came over LCM (cdpr-sim's summary); null before the first. A copy, made when it
  // was submitted: the planner may plan the next goal into its own slot meanwhile.
  const control::CheckedMove* last_submitted() const { return submitted_count_ > 0 ? &last_submitted_ : nullptr; }
  LawKind last_submitted_law() const { return last_submitted_law_; }

  // A SHUTDOWN delivered while the drives were never brought up (the controller cannot take it: the
  // program ends as commanded).
  const std::atomic<bool>& shutdown_while_off() const { return shutdown_while_off_; }

  std::uint64_t received() const { return received_.load(); }
  std::uint64_t refused() const { return refused_.load(); }
  std::uint64_t submitted() const { return submitted_.load(); }
  // Refusals not published as events (the rate limit), so far.
  std::uint64_t suppressed() const { return suppressed_total_.load(); }
  // Refused per check (auth::Check), and refused as busy or by a bound.
  std::uint64_t refused_by(auth::Check c) const { return verifier_ ? verifier_->count(c) : 0; }
  // "refused: 3 unknown sender, 1 bad MAC, ..." ("" when none): for the summary.
  std::string refusal_counts() const;

 private:
  // The command a datagram claims to be, and whether its refusal is published whatever the rate
  // limit (a known sender's: its client needs the answer).
  struct Claim {
    AnswerTo to;
    bool answered_always = false;
    std::string who;     // the operator's name when the sender is a known key
    bool quiet = false;  // no audit line (a request for the nonce)
  };
  struct Snapshot;
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void take_latched(const cdpr::command_t& cmd, const Snapshot& now, const Claim& to);
  void refuse(std::uint64_t utime, const std::string& why, Status status, const Claim& to);
  void hand(const AnswerTo& to);  // books a command handed to the cycle (its answer comes from the controller)
  void audit_line(const Claim& to, const std::string& what);
  void reload();
  static std::atomic<bool>& reload_requested();  // set by SIGHUP
  static void install_reload_signal();
  static Result<std::vector<auth::Key>> load_configured_keys(const TelemetryConfig& config);
  void run();
  void every_second(std::uint64_t utime);  // once a second: a new nonce, NONCE, the suppressed refusals
  void plan_loop();
  void plan_goal(const MoveRequest& request, std::uint32_t stops_before, const Claim& to);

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

  CommandSecurity security_;
  bool security_set_ = false;
  std::unique_ptr<auth::Verifier> verifier_;
  Telemetry* telemetry_ = nullptr;
  const Robot* robot_ = nullptr;
  control::SetpointLimits limits_;
  MoveDefaults defaults_;
  lcm::Subscription* subscription_ = nullptr;
  lcm::Subscription* stop_subscription_ = nullptr;  // the stop lane (prefix + STOP)
  std::string command_channel_, stop_channel_;
  static constexpr int kLaneCapacity = 4096;
  AnswerBook book_;
  AuditLog audit_;
  std::atomic<std::uint32_t> handed_{0};  // the last serial handed to the cycle
  std::uint32_t delivered_ = 0;           // (control thread) the last serial deliver() took
  std::thread thread_, planner_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> received_{0}, refused_{0}, submitted_{0}, suppressed_total_{0}, busy_{0}, bounded_{0},
      not_in_fault_{0};

  alignas(64) std::atomic<std::uint32_t> sequence_{0};
  Snapshot snapshot_;
  Vec6<double> last_pose_ = Vec6<double>::Zero();  // (control thread) the last streamed pose
  control::CheckedMove last_submitted_;            // (control thread) see last_submitted()
  LawKind last_submitted_law_ = LawKind::kShaped;
  std::uint64_t submitted_count_ = 0;

  // The latched commands (bits kLatch*), set by the LCM thread, taken by the control thread.
  static constexpr unsigned kLatchStop = 1u, kLatchQuickStop = 2u, kLatchShutdown = 4u, kLatchReset = 8u,
                            kLatchEnable = 16u;
  std::atomic<unsigned> latched_{0};
  std::atomic<bool> shutdown_while_off_{false};
  std::atomic<std::uint32_t> stops_{0};  // stop-like commands latched so far (a plan begun before one is stale)

  // The planner's one slot (under plan_mutex_): a goal to plan; then the mailbox to the cycle.
  std::mutex plan_mutex_;
  std::condition_variable plan_cv_;
  bool goal_waiting_ = false, planning_ = false;
  MoveRequest goal_;
  Claim goal_answer_;
  std::uint32_t goal_stops_ = 0;
  // The mailbox: 0 empty, 1 a move waiting for the cycle.
  std::atomic<int> mailbox_{0};
  control::CheckedMove move_;
  LawKind move_law_ = LawKind::kShaped;

  // The rate limit of refusal events (LCM thread): a window of one second.
  std::uint64_t window_start_us_ = 0, next_tick_us_ = 0;
  int window_events_ = 0, window_answered_ = 0;
  std::uint64_t window_suppressed_ = 0;
  std::mutex refuse_mutex_;  // refusals come from the LCM thread and the planner
  std::vector<std::uint8_t> nonce_buffer_;
};

}  // namespace cdpr::host
