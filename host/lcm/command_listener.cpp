#include "cdpr/host/lcm/command_listener.hpp"

#include <cstdint>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <signal.h>

#include "cdpr/command_t.hpp"
#include "cdpr/nonce_t.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/statics/hanging_guess.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/auth/operators.hpp"
#include "cdpr/host/config/workspace_region.hpp"
#include "cdpr/host/control/event_text.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"

namespace cdpr::host {
std::string CommandSecurity::describe() const {
  if (insecure)
    return "commands: INSECURE (--insecure-commands: anyone who reaches the LCM port can command the robot)";
  if (keys.empty()) return "commands over LCM: none taken (no --command-key; --insecure-commands to take any)";
  return "commands: authenticated (" + std::to_string(keys.size()) + (keys.size() == 1 ? " key" : " keys") + ")";
}

namespace {
std::uint64_t steady_us() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
}
constexpr int kRefusalEventsPerSecond = 10, kAnsweredRefusalsPerSecond = 100;
}  // namespace

CommandListener::~CommandListener() {
  stop();
}

Error CommandListener::start(Telemetry& telemetry, const Robot& robot, const control::SetpointLimits& limits,
                             const MoveDefaults& defaults) {
  if (!telemetry.lcm()) {
    return make_error(Status::kInvalidArgument, "commands need LCM (no --lcm-url)");
  }
  telemetry_ = &telemetry;
  robot_ = &robot;
  limits_ = limits;
  defaults_ = defaults;
  if (!security_set_) {  // from the program's options
    security_ = CommandSecurity{};
    auto keys = load_configured_keys(telemetry.config());
    if (!keys) return keys.error();
    security_.keys = *keys;
    security_.insecure =
        telemetry.config().insecure_commands || (telemetry.config().insecure_without_key && security_.keys.empty());
  }
  std::printf("%s\n", security_.describe().c_str());
  for (const auth::Key& k : security_.keys)
    std::printf("  operator %s (sender %016llx): %s\n", k.name.c_str(), static_cast<unsigned long long>(k.id),
                auth::permissions_text(k.may).c_str());
  std::fflush(stdout);
  if (Error e = audit_.open(telemetry.config().audit_path)) return e;
  telemetry.set_audit(&audit_);
  if (!security_.insecure && !security_set_) install_reload_signal();  // (insecure: SIGHUP still ends it)
  auth::Signer* signer = telemetry.signer();
  if (!signer)
    return make_error(Status::kInvalidArgument, "commands need the program's identity (telemetry not started)");
  std::printf("identity: ed25519:%s%s\n", auth::hex(signer->public_key()).c_str(),
              telemetry.identity_ephemeral()
                  ? " (a new one at every start, no --identity: operators cannot pin it across restarts)"
                  : "");
  std::fflush(stdout);
  command_channel_ = telemetry.prefix() + "COMMAND";
  stop_channel_ = telemetry.prefix() + "STOP";
  verifier_ = std::make_unique<auth::Verifier>(command_channel_, signer->public_key());
  for (const auth::Key& k : security_.keys) {
    const Error e = verifier_->add_key(k);
    if (e) {
      return make_error(e.status, "--command-key: " + e.message);
    }
  }
  telemetry.set_answers(&book_);
  // Two lanes, each its own LCM subscription with its own queue (LCM drops a datagram only when the
  // queue of its channel is full): COMMAND takes everything, STOP only STOP, QUICK_STOP and SHUTDOWN
  // (cdpr-command sends those there), so a flood on COMMAND never fills the stop lane. The handler
  // costs about a microsecond a bad datagram (no planning, one MAC at most), so neither fills
  // unless the thread is starved: each holds 4096.
  subscription_ = telemetry.lcm()->subscribe(command_channel_, &CommandListener::on_message, this);
  stop_subscription_ = telemetry.lcm()->subscribe(stop_channel_, &CommandListener::on_message, this);
  if (!subscription_ || !stop_subscription_) {
    return make_error(Status::kInvalidArgument,
                      "LCM: cannot subscribe to " + command_channel_ + " and " + stop_channel_);
  }
  subscription_->setQueueCapacity(kLaneCapacity);
  stop_subscription_->setQueueCapacity(kLaneCapacity);
  running_ = true;
  next_tick_us_ = 0;  // the first nonce at once
  planner_ = std::thread([this] { plan_loop(); });
  thread_ = std::thread([this] { run(); });
  return Error::ok();
}

void CommandListener::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(plan_mutex_);
    running_ = false;
  }
  plan_cv_.notify_all();
  thread_.join();
  planner_.join();  // at most the one bounded plan in progress
  if (telemetry_ && telemetry_->lcm() && subscription_) telemetry_->lcm()->unsubscribe(subscription_);
  if (telemetry_ && telemetry_->lcm() && stop_subscription_) telemetry_->lcm()->unsubscribe(stop_subscription_);
  if (telemetry_) telemetry_->set_answers(nullptr);
  if (telemetry_) telemetry_->set_audit(nullptr);
  subscription_ = stop_subscription_ = nullptr;
  // Said in every summary: how commands were taken, and what was refused.
  std::printf("%s; commands received %llu, refused %llu (%s), %llu refusals not shown one by one\n",
              security_.describe().c_str(), static_cast<unsigned long long>(received()),
              static_cast<unsigned long long>(refused()), refusal_counts().c_str(),
              static_cast<unsigned long long>(suppressed()));
  std::fflush(stdout);
}

void CommandListener::run() {
  run_at_normal_priority("cdpr-commands");  // never the control thread's SCHED_FIFO
  while (running_.load()) {
    telemetry_->lcm()->handleTimeout(20);  // one datagram at most, then the clock
    if (reload_requested().exchange(false)) reload();
    const std::uint64_t now = steady_us();
    if (now >= next_tick_us_) {
      next_tick_us_ = now + 1000000;
      every_second(read_snapshot().utime);
    }
  }
}

void CommandListener::every_second(std::uint64_t utime) {
  verifier_->rotate();
  auth::Signer& signer = *telemetry_->signer();
  signer.set_nonce(verifier_->nonce());  // every signed message says the nonce current when signed
  cdpr::nonce_t n{};
  n.utime = static_cast<std::int64_t>(utime);
  n.current = verifier_->nonce();
  n.previous = verifier_->previous_nonce();
  n.authenticated = !security_.insecure;
  std::memcpy(n.identity, signer.public_key().data(), sizeof n.identity);
  nonce_buffer_.resize(static_cast<std::size_t>(n.getEncodedSize()));
  n.encode(nonce_buffer_.data(), 0, static_cast<int>(nonce_buffer_.size()));
  const std::string channel = telemetry_->prefix() + "NONCE";
  signer.sign(channel, nonce_buffer_.data(), static_cast<int>(nonce_buffer_.size()));
  telemetry_->lcm()->publish(channel, nonce_buffer_.data(), static_cast<unsigned>(nonce_buffer_.size()));
  std::uint64_t suppressed = 0;
  {
    std::lock_guard<std::mutex> lock(refuse_mutex_);
    suppressed = window_suppressed_;
    window_suppressed_ = 0;
  }
  if (suppressed > 0)
    audit_.write(std::to_string(suppressed) + " more datagrams refused within the last second, not shown one by one (" +
                 refusal_counts() + ")");
  if (suppressed > 0)
    telemetry_->publish_refusal(utime,
                                "command refused: " + std::to_string(suppressed) +
                                    " more commands refused within the last second, not shown one by one (" +
                                    refusal_counts() + ")",
                                Status::kRefused);
}

std::string CommandListener::refusal_counts() const {
  std::string out;
  for (int k = 1; k < auth::kChecks; ++k) {
    const std::uint64_t n = refused_by(static_cast<auth::Check>(k));
    if (n > 0)
      out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + auth::check_name(static_cast<auth::Check>(k));
  }
  if (busy_.load() > 0) out += (out.empty() ? "" : ", ") + std::to_string(busy_.load()) + " busy";
  if (bounded_.load() > 0) out += (out.empty() ? "" : ", ") + std::to_string(bounded_.load()) + " beyond a bound";
  if (not_in_fault_.load() > 0)
    out += (out.empty() ? "" : ", ") + std::to_string(not_in_fault_.load()) + " reset outside a fault";
  return out.empty() ? "none" : "so far: " + out;
}

// ---- the control thread ----------------------------------------------------------------------------

void CommandListener::observe(std::uint64_t utime, const control::WinchController& c) {
  if (c.state() == control::ControllerState::kMoving || c.state() == control::ControllerState::kStopping)
    last_pose_ = c.setpoint().pose;
  const std::uint32_t s = sequence_.load(std::memory_order_relaxed);
  sequence_.store(s + 1, std::memory_order_relaxed);  // odd: writing
  std::atomic_thread_fence(std::memory_order_release);
  snapshot_.utime = utime;
  snapshot_.state = c.state();
  snapshot_.pending = c.move_pending() || mailbox_.load(std::memory_order_relaxed) != 0;
  snapshot_.n = static_cast<int>(c.commanded_lengths().size());
  for (int i = 0; i < snapshot_.n; ++i) snapshot_.lengths[i] = c.commanded_lengths()[i];
  for (int k = 0; k < 6; ++k) snapshot_.pose[k] = last_pose_[k];
  std::atomic_thread_fence(std::memory_order_release);
  sequence_.store(s + 2, std::memory_order_release);  // even: done
}

CommandListener::Snapshot CommandListener::read_snapshot() const {
  for (;;) {
    const std::uint32_t before = sequence_.load(std::memory_order_acquire);
    if (before & 1u) continue;
    Snapshot copy;
    std::memcpy(static_cast<void*>(&copy), &snapshot_, sizeof(Snapshot));
    std::atomic_thread_fence(std::memory_order_acquire);
    if (sequence_.load(std::memory_order_relaxed) == before) return copy;
  }
}

void CommandListener::deliver(control::WinchController& c) {
  // What was handed so far, read before the latches: a command handed after this is not counted
  // as delivered in this step even if its latch is taken now (it is never bound to an answer too
  // early; at worst to none).
  const std::uint32_t handed = handed_.load(std::memory_order_acquire);
  // The latched commands first, every step: a stop is never behind a move or another command.
  const unsigned f = latched_.exchange(0, std::memory_order_acq_rel);
  const bool stopping = (f & (kLatchStop | kLatchQuickStop | kLatchShutdown)) != 0;
  const bool off = c.state() == control::ControllerState::kOff;
  if (f & kLatchQuickStop) c.quick_stop();
  if ((f & kLatchShutdown) && off) shutdown_while_off_.store(true, std::memory_order_release);
  if ((f & kLatchShutdown) && !off) c.shutdown();
  if ((f & kLatchStop) && !(f & (kLatchQuickStop | kLatchShutdown))) c.stop_move();
  if ((f & kLatchReset) && !stopping && c.state() == control::ControllerState::kFault) c.reset_fault();
  // ENABLE: the drives are brought up (and enabled) only now, never by a start of the program.
  if ((f & kLatchEnable) && !stopping && off) c.start();
  if (mailbox_.load(std::memory_order_acquire) == 1) {
    // A move planned before a stop is stale (the planner checked stops_ when it finished; this is
    // the stop latched since).
    if (!stopping && c.submit(move_) == Status::kOk) {
      submitted_.fetch_add(1, std::memory_order_relaxed);
      last_submitted_ = move_;  // a fixed-size copy, no heap
      last_submitted_law_ = move_law_;
      ++submitted_count_;
    }
    mailbox_.store(0, std::memory_order_release);
  }
  delivered_ = handed;
}

void CommandListener::hand(const AnswerTo& to) {
  const std::uint32_t serial = book_.add(to);
  std::uint32_t was = handed_.load(std::memory_order_relaxed);
  while (was < serial && !handed_.compare_exchange_weak(was, serial, std::memory_order_acq_rel)) {
  }
}

// ---- the listener's thread -------------------------------------------------------------------------

void CommandListener::refuse(std::uint64_t utime, const std::string& why, Status status, const Claim& to) {
  refused_.fetch_add(1);
  {
    std::lock_guard<std::mutex> lock(refuse_mutex_);
    const std::uint64_t now = steady_us();
    if (now - window_start_us_ >= 1000000) {
      window_start_us_ = now;
      window_events_ = window_answered_ = 0;
    }
    // The rate limit: 10 a second; a known sender's refusal (its client retries on a stale nonce or
    // an old counter) has a budget of its own, 100 a second, so that a flood of unknown senders
    // cannot silence it, nor a flood forged with a known sender's id cost more than 100 signatures
    // a second.
    const bool within = window_events_ < kRefusalEventsPerSecond;
    const bool answered = to.answered_always && window_answered_ < kAnsweredRefusalsPerSecond;
    if (!within && !answered) {
      ++window_suppressed_;
      suppressed_total_.fetch_add(1);
      return;
    }
    if (within) {
      ++window_events_;
    } else {
      ++window_answered_;
    }
  }
  if (!to.quiet) audit_line(to, "refused: " + why);
  telemetry_->publish_refusal(utime, "command refused: " + why, status, to.to);
}

namespace {

// The command a datagram claims to be (sender, counter, command), read from its raw bytes before
// it is trusted: a refusal names it, so that the sender's client knows the refusal is its own.
AnswerTo claimed(const void* data, int size) {
  AnswerTo to;
  const auto* b = static_cast<const std::uint8_t*>(data);
  const auth::Layout l = auth::command_layout(b, size);
  if (!l.ok || size < l.counter + 8) return to;
  auto be64 = [b](int at) {
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v = (v << 8) | b[at + k];
    return static_cast<std::int64_t>(v);
  };
  to.sender = be64(l.sender);
  to.counter = be64(l.counter);
  to.command = static_cast<std::int8_t>(b[16]);  // after the fingerprint and utime
  return to;
}

std::int64_t claimed_nonce(const void* data, int size) {
  const auto* b = static_cast<const std::uint8_t*>(data);
  const auth::Layout l = auth::command_layout(b, size);
  if (!l.ok || size < l.nonce + 8) return -1;
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v = (v << 8) | b[l.nonce + k];
  return static_cast<std::int64_t>(v);
}

bool stop_like(std::int8_t command) {
  return command == cdpr::command_t::STOP || command == cdpr::command_t::QUICK_STOP ||
         command == cdpr::command_t::SHUTDOWN;
}

}  // namespace

void CommandListener::on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  received_.fetch_add(1);
  const Snapshot now = read_snapshot();
  const int size = rbuf->data_size > 1u << 30 ? 1 << 30 : static_cast<int>(rbuf->data_size);
  if (size > auth::kMaxCommandBytes) {                             // unread: a command is a few hundred bytes
    if (!security_.insecure) verifier_->verify(rbuf->data, size);  // counted as oversized
    refuse(now.utime,
           "oversized datagram (" + std::to_string(size) + " bytes; a command is at most " +
               std::to_string(auth::kMaxCommandBytes) + ")",
           Status::kRefused, {});
    return;
  }
  Claim to;
  to.to = claimed(rbuf->data, size);
  const auth::Key* who = nullptr;
  if (!security_.insecure) {
    const auth::Check check = verifier_->verify_on(channel, rbuf->data, size, &who);
    to.who = who ? who->name : "";
    if (check != auth::Check::kOk) {
      to.to.check = static_cast<std::int8_t>(check);
      // A known sender's stale nonce or old counter: answered whatever the rate (its client retries
      // once, with the nonce this answer carries or above the floor it names).
      to.answered_always = who && (check == auth::Check::kStaleNonce || check == auth::Check::kReplayedCounter);
      if (check == auth::Check::kReplayedCounter) to.to.counter_floor = verifier_->last_counter(to.to.sender);
      // A nonce of 0 asks for the current one (cdpr-command's first stop, before any NONCE is heard):
      // answered, not an audit line.
      to.quiet = check == auth::Check::kStaleNonce && claimed_nonce(rbuf->data, size) == 0;
      refuse(now.utime,
             to.quiet ? std::string("no nonce given: the current one is in this answer; nothing moves")
                      : std::string("not authenticated: ") + auth::check_name(check) + "; nothing moves",
             Status::kRefused, to);
      return;
    }
    to.answered_always = true;  // authenticated: every answer is published
  }
  cdpr::command_t cmd;
  MoveRequest req;
  if (const Error e = decode_command(rbuf->data, size, robot_->n, defaults_, cmd, req)) {
    if (e.status == Status::kOutOfRange) bounded_.fetch_add(1);
    refuse(now.utime, e.message, e.status, to);
    return;
  }
  if (channel == stop_channel_ && !stop_like(cmd.command)) {
    refuse(now.utime, "only STOP, QUICK_STOP and SHUTDOWN are taken on " + stop_channel_, Status::kRefused, to);
    return;
  }
  const unsigned needs = auth::permission_for(cmd.command);
  if (who && needs != 0 && (who->may & needs) == 0) {  // a stop needs no permission
    refuse(now.utime,
           "not permitted: " + who->name + " may " + auth::permissions_text(who->may) + ", not " +
               auth::permission_name(needs),
           Status::kRefused, to);
    return;
  }
  if (cmd.command != cdpr::command_t::MOVE) {
    take_latched(cmd, now, to);
    return;
  }
  if (const Error e = within_reach(*robot_, req.to)) {
    bounded_.fetch_add(1);
    refuse(now.utime, e.message, e.status, to);
    return;
  }
  {  // to the planner, never planned here
    std::lock_guard<std::mutex> lock(plan_mutex_);
    if (!(goal_waiting_ || planning_ || mailbox_.load() != 0)) {
      audit_line(to, "taken: the goal goes to the planner");
      goal_ = req;
      goal_answer_ = to;
      goal_stops_ = stops_.load(std::memory_order_acquire);
      goal_waiting_ = true;
      plan_cv_.notify_one();
      return;
    }
  }
  busy_.fetch_add(1);
  refuse(now.utime, "busy: another goal is being planned or waits to start", Status::kWrongState, to);
}

// STOP, QUICK_STOP, SHUTDOWN, RESET, ENABLE: latched bits the control thread reads before every step.
void CommandListener::take_latched(const cdpr::command_t& cmd, const Snapshot& now, const Claim& to) {
  const unsigned bit = cmd.command == cdpr::command_t::STOP         ? kLatchStop
                       : cmd.command == cdpr::command_t::QUICK_STOP ? kLatchQuickStop
                       : cmd.command == cdpr::command_t::SHUTDOWN   ? kLatchShutdown
                       : cmd.command == cdpr::command_t::ENABLE     ? kLatchEnable
                                                                    : kLatchReset;
  if (bit == kLatchEnable) {
    if (now.state != control::ControllerState::kOff) {
      refuse(
          now.utime,
          std::string("enable: the drives are already brought up (") + control::controller_state_name(now.state) + ")",
          Status::kWrongState, to);
      return;
    }
    audit_line(to, "taken: bringing the drives up");
    telemetry_->publish_note(now.utime, "ENABLE command: bringing the drives up and enabling them", to.to);
    latched_.fetch_or(bit, std::memory_order_acq_rel);
    return;
  }
  if (bit == kLatchReset && now.state != control::ControllerState::kFault) {
    not_in_fault_.fetch_add(1);
    refuse(now.utime, "reset: the controller is not in a fault", Status::kWrongState, to);
    return;
  }
  audit_line(to, "taken: latched for the next cycle");
  if (bit == kLatchShutdown && now.state == control::ControllerState::kOff)  // the controller cannot take it
    telemetry_->publish_note(now.utime, "shutdown command: the drives were never enabled; the program ends", to.to);
  else
    hand(to.to);  // the controller's own event answers it
  if (bit != kLatchReset) stops_.fetch_add(1, std::memory_order_acq_rel);
  latched_.fetch_or(bit, std::memory_order_acq_rel);
}

}  // namespace cdpr::host
