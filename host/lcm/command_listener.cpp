#include "cdpr/host/lcm/command_listener.hpp"

#include <cstdint>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "cdpr/command_t.hpp"
#include "cdpr/nonce_t.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/statics/hanging_guess.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/control/event_text.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"

namespace cdpr::host {
namespace {}  // namespace

namespace {

// lcm-gen 1.3.1 decodes a string of declared length L as assign(p, L − 1) after checking only
// L ≤ what is left: L ≤ 0 throws std::length_error out of decode() (the fuzzer found it), which
// would end the program from a single malformed datagram. The layout (the strings' lengths) is
// walked first, on the raw bytes (auth::command_layout), and must end exactly with the MAC.
bool well_formed(const void* data, int size) {
  if (size > auth::kMaxCommandBytes) return false;
  const auth::Layout l = auth::command_layout(static_cast<const std::uint8_t*>(data), size);
  return l.ok && l.end == size;
}

// Text from the wire, echoed into events and the journal: at most 24 bytes, anything but printable
// ASCII as \xNN (no escape sequences, no line breaks), and "..." when cut.
std::string echo(const std::string& s) {
  std::string out;
  const std::size_t n = s.size() < 24 ? s.size() : 24;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\' && c != '\'') {
      out += static_cast<char>(c);
    } else {
      char b[5];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    }
  }
  if (s.size() > n) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

// A number of a goal against its bound, named: "" when inside.
std::string out_of_bounds(const char* name, double v, double lo, double hi, const char* unit) {
  if (v >= lo && v <= hi) return "";
  char b[160];
  std::snprintf(b, sizeof b, "%s = %g%s is outside its bound [%g, %g]%s", name, v, unit, lo, hi, unit);
  return b;
}

}  // namespace

Status decode_command(const void* data, int size, int cables, const MoveDefaults& defaults, cdpr::command_t& cmd,
                      MoveRequest& req, std::string& why) {
  if (size < 0 || !data || !well_formed(data, size) || cmd.decode(data, 0, size) < 0) {
    why = "a malformed message (not a cdpr.command_t of this version)";
    return Status::kInvalidArgument;
  }
  if (cmd.command != cdpr::command_t::MOVE) {
    if (cmd.command < cdpr::command_t::STOP || cmd.command > cdpr::command_t::ENABLE) {
      why = "unknown command " + std::to_string(cmd.command);
      return Status::kInvalidArgument;
    }
    return Status::kOk;
  }
  Vec6<double> goal;
  for (int k = 0; k < 6; ++k) goal[k] = cmd.goal[k];
  if (!goal.allFinite() || !std::isfinite(cmd.T) || !std::isfinite(cmd.alpha)) {
    why = "the goal or the law's parameters are not finite numbers";
    return Status::kNotFinite;
  }
  // The program's controlled coordinates (--controlled), else the robot's default.
  CoordinateSplit controlled = defaults.controlled;
  if (controlled.n != cables && default_controlled_split(cables, controlled) != Status::kOk) {
    why = "no controlled coordinates for " + std::to_string(cables) + " cables";
    return Status::kInvalidArgument;
  }
  req = defaults.request(Vec6<double>::Zero(), goal, controlled);
  if (!cmd.law.empty() && !parse_law_kind(cmd.law.c_str(), req.kind)) {
    why = "unknown law '" + echo(cmd.law) + "' (std, is, std-long)";
    return Status::kInvalidArgument;
  }
  if (!cmd.shaper.empty() && !parse_shaper_kind(cmd.shaper.c_str(), req.shaper)) {
    std::string kinds;
    for (ShaperKind k : kShaperKinds) kinds += std::string(kinds.empty() ? "" : ", ") + shaper_kind_name(k);
    why = "unknown shaper '" + echo(cmd.shaper) + "' (" + kinds + ")";
    return Status::kInvalidArgument;
  }
  // 0 = the program's default; anything else within the bounds (each named when not).
  namespace b = bounds;
  if (cmd.T != 0.0) req.T = cmd.T;
  if (cmd.alpha != 0.0) req.alpha = cmd.alpha;
  for (int k = 0; k < 6; ++k) {
    const char* names[6] = {"goal x", "goal y", "goal z", "goal e1", "goal e2", "goal e3"};
    why = out_of_bounds(names[k], goal[k], -b::kMaxCoordinate, b::kMaxCoordinate, "");
    if (!why.empty()) return Status::kOutOfRange;
  }
  why = out_of_bounds("T", req.T, b::kMinT, b::kMaxT, " s");
  if (why.empty()) why = out_of_bounds("alpha", req.alpha, b::kMinAlpha, b::kMaxAlpha, "");
  if (why.empty()) why = out_of_bounds("jerk time", req.jerk_time, 0.0, std::fmin(b::kMaxJerkTime, req.T), " s");
  if (why.empty()) why = out_of_bounds("tolerance", req.v_tol, b::kMinTolerance, b::kMaxTolerance, "");
  return why.empty() ? Status::kOk : Status::kOutOfRange;
}

std::string CommandSecurity::describe() const {
  if (insecure)
    return "commands: INSECURE (--insecure-commands: anyone who reaches the LCM port can command the robot)";
  if (keys.empty()) return "commands over LCM: none taken (no --command-key; --insecure-commands to take any)";
  return "commands: authenticated (" + std::to_string(keys.size()) + (keys.size() == 1 ? " key" : " keys") + ")";
}

std::string outside_reach(const Robot& robot, const Vec6<double>& goal) {
  Vec3<double> lo = robot.cables[0].d, hi = robot.cables[0].d;
  for (int i = 1; i < robot.n; ++i) {
    lo = lo.cwiseMin(robot.cables[i].d);
    hi = hi.cwiseMax(robot.cables[i].d);
  }
  const Vec3<double> span = hi - lo;
  const double size = span.maxCoeff();
  const double low[3] = {lo.x() - 0.5 * span.x(), lo.y() - 0.5 * span.y(), lo.z() - 2.0 * size};
  const double high[3] = {hi.x() + 0.5 * span.x(), hi.y() + 0.5 * span.y(), hi.z() + 0.5 * span.z()};
  char b[200];
  for (int k = 0; k < 3; ++k)
    if (!(goal[k] >= low[k] && goal[k] <= high[k])) {
      std::snprintf(b, sizeof b, "goal %s = %g m is outside the robot's reach [%.3f, %.3f] m (its pulleys' box)",
                    coordinate_name(k), goal[k], low[k], high[k]);
      return b;
    }
  for (int k = 3; k < 6; ++k)
    if (!(std::fabs(goal[k]) <= 0.5 * kPi)) {
      std::snprintf(b, sizeof b, "goal %s = %g rad is outside the robot's reach [-pi/2, pi/2]", coordinate_name(k),
                    goal[k]);
      return b;
    }
  return "";
}

namespace {
std::uint64_t steady_us() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
          .count());
}
constexpr int kRefusalEventsPerSecond = 10;
}  // namespace

CommandListener::~CommandListener() {
  stop();
}

Error CommandListener::start(Telemetry& telemetry, const Robot& robot, const control::StepLimits& limits,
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
    for (const std::string& f : telemetry.config().command_keys) {
      auto key = auth::load_key(f);
      if (!key.ok()) {
        return make_error(key.error().status, "--command-key: " + key.error().message);
      }
      security_.keys.push_back(*key);
    }
    security_.insecure =
        telemetry.config().insecure_commands || (telemetry.config().insecure_without_key && security_.keys.empty());
  }
  std::printf("%s\n", security_.describe().c_str());
  std::fflush(stdout);
  verifier_ = std::make_unique<auth::Verifier>(telemetry.prefix() + "COMMAND");
  for (const auth::Key& k : security_.keys) {
    const Error e = verifier_->add_key(k);
    if (e) {
      return make_error(e.status, "--command-key: " + e.message);
    }
  }
  subscription_ = telemetry.lcm()->subscribe(telemetry.prefix() + "COMMAND", &CommandListener::on_message, this);
  if (!subscription_) {
    return make_error(Status::kInvalidArgument, "LCM: cannot subscribe to " + telemetry.prefix() + "COMMAND");
  }
  // Room for a burst: the handler takes microseconds a datagram (it never plans), so a flood does
  // not fill it unless the thread is starved; a full queue drops the newest.
  subscription_->setQueueCapacity(256);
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
  subscription_ = nullptr;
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
    const std::uint64_t now = steady_us();
    if (now >= next_tick_us_) {
      next_tick_us_ = now + 1000000;
      tick(read_snapshot().utime);
    }
  }
}

void CommandListener::tick(std::uint64_t utime) {
  verifier_->rotate();
  cdpr::nonce_t n{};
  n.utime = static_cast<std::int64_t>(utime);
  n.nonce = verifier_->nonce();
  n.previous = verifier_->previous_nonce();
  n.authenticated = !security_.insecure;
  nonce_buffer_.resize(static_cast<std::size_t>(n.getEncodedSize()));
  n.encode(nonce_buffer_.data(), 0, static_cast<int>(nonce_buffer_.size()));
  telemetry_->lcm()->publish(telemetry_->prefix() + "NONCE", nonce_buffer_.data(),
                             static_cast<unsigned>(nonce_buffer_.size()));
  std::uint64_t suppressed = 0;
  {
    std::lock_guard<std::mutex> lock(refuse_mutex_);
    suppressed = window_suppressed_;
    window_suppressed_ = 0;
  }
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
}

// ---- the listener's thread -------------------------------------------------------------------------

void CommandListener::refuse(std::uint64_t utime, const std::string& why, Status status) {
  refused_.fetch_add(1);
  {
    std::lock_guard<std::mutex> lock(refuse_mutex_);
    const std::uint64_t now = steady_us();
    if (now - window_start_us_ >= 1000000) {
      window_start_us_ = now;
      window_events_ = 0;
    }
    if (window_events_ >= kRefusalEventsPerSecond) {
      ++window_suppressed_;
      suppressed_total_.fetch_add(1);
      return;
    }
    ++window_events_;
  }
  telemetry_->publish_refusal(utime, "command refused: " + why, status);
}

void CommandListener::on_message(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  received_.fetch_add(1);
  const Snapshot now = read_snapshot();
  const int size = rbuf->data_size > 1u << 30 ? 1 << 30 : static_cast<int>(rbuf->data_size);
  if (size > auth::kMaxCommandBytes) {                             // unread: a command is a few hundred bytes
    if (!security_.insecure) verifier_->verify(rbuf->data, size);  // counted as oversized
    refuse(now.utime,
           "oversized datagram (" + std::to_string(size) + " bytes; a command is at most " +
               std::to_string(auth::kMaxCommandBytes) + ")",
           Status::kRefused);
    return;
  }
  if (!security_.insecure) {
    const auth::Check check = verifier_->verify(rbuf->data, size);
    if (check != auth::Check::kOk) {
      refuse(now.utime, std::string("not authenticated: ") + auth::check_name(check) + "; nothing moves",
             Status::kRefused);
      return;
    }
  }
  cdpr::command_t cmd;
  MoveRequest req;
  std::string why;
  const Status decoded = decode_command(rbuf->data, size, robot_->n, defaults_, cmd, req, why);
  if (decoded != Status::kOk) {
    if (decoded == Status::kOutOfRange) bounded_.fetch_add(1);
    refuse(now.utime, why, decoded);
    return;
  }
  if (cmd.command != cdpr::command_t::MOVE) {
    const unsigned bit = cmd.command == cdpr::command_t::STOP         ? kLatchStop
                         : cmd.command == cdpr::command_t::QUICK_STOP ? kLatchQuickStop
                         : cmd.command == cdpr::command_t::SHUTDOWN   ? kLatchShutdown
                         : cmd.command == cdpr::command_t::ENABLE     ? kLatchEnable
                                                                      : kLatchReset;
    if (bit == kLatchEnable) {
      if (now.state != control::ControllerState::kOff) {
        refuse(now.utime,
               std::string("enable: the drives are already brought up (") + control::controller_state_name(now.state) +
                   ")",
               Status::kWrongState);
        return;
      }
      telemetry_->publish_note(now.utime, "ENABLE command: bringing the drives up and enabling them");
      latched_.fetch_or(bit, std::memory_order_acq_rel);
      return;
    }
    if (bit == kLatchReset && now.state != control::ControllerState::kFault) {
      not_in_fault_.fetch_add(1);
      refuse(now.utime, "reset: the controller is not in a fault", Status::kWrongState);
      return;
    }
    if (bit != kLatchReset) stops_.fetch_add(1, std::memory_order_acq_rel);
    latched_.fetch_or(bit, std::memory_order_acq_rel);
    return;
  }
  const std::string reach = outside_reach(*robot_, req.to);
  if (!reach.empty()) {
    bounded_.fetch_add(1);
    refuse(now.utime, reach, Status::kOutOfRange);
    return;
  }
  {  // to the planner, never planned here
    std::lock_guard<std::mutex> lock(plan_mutex_);
    if (!(goal_waiting_ || planning_ || mailbox_.load() != 0)) {
      goal_ = req;
      goal_stops_ = stops_.load(std::memory_order_acquire);
      goal_waiting_ = true;
      plan_cv_.notify_one();
      return;
    }
  }
  busy_.fetch_add(1);
  refuse(now.utime, "busy: another goal is being planned or waits to start", Status::kWrongState);
}

// ---- the planner's thread --------------------------------------------------------------------------

void CommandListener::plan_loop() {
  run_at_normal_priority("cdpr-planner");
  std::unique_lock<std::mutex> lock(plan_mutex_);
  for (;;) {
    plan_cv_.wait(lock, [this] { return goal_waiting_ || !running_.load(); });
    if (!running_.load()) return;
    const MoveRequest req = goal_;
    const std::uint32_t stops = goal_stops_;
    goal_waiting_ = false;
    planning_ = true;
    lock.unlock();
    plan_goal(req, stops);
    lock.lock();
    planning_ = false;
  }
}

void CommandListener::plan_goal(const MoveRequest& request, std::uint32_t stops_before) {
  MoveRequest req = request;
  const Snapshot now = read_snapshot();
  if (now.state != control::ControllerState::kHolding || now.pending) {
    refuse(now.utime,
           std::string("the controller is ") + control::controller_state_name(now.state) +
               (now.pending ? " with a move pending" : "") + ": a goal is taken only when holding",
           Status::kWrongState);
    return;
  }
  // From the equilibrium at the winches' lengths (the last streamed pose is the guess).
  VecN<double> lengths(now.n);
  for (int i = 0; i < now.n; ++i) lengths[i] = now.lengths[i];
  Vec6<double> guess;
  for (int k = 0; k < 6; ++k) guess[k] = now.pose[k];
  EquilibriumAnalysis here;
  Status st = guess.norm() > 0.0 ? analyse_at_lengths(*robot_, lengths, guess, AnalysisOptions{}, here)
                                 : Status::kNoConvergence;
  if (st != Status::kOk &&
      hanging_pose_guess(*robot_, lengths, guess) == Status::kOk)  // no pose known: from the lengths alone
    st = analyse_at_lengths(*robot_, lengths, guess, AnalysisOptions{}, here);
  if (st != Status::kOk) {
    refuse(now.utime, std::string("no equilibrium at the winches' lengths to start from: ") + status_message(st), st);
    return;
  }
  req.from = here.pose;
  if (null_move(req.from, req.to, req.controlled)) {
    refuse(now.utime, "nothing to do: the goal's controlled coordinates are where the platform is",
           Status::kInvalidArgument);
    return;
  }
  PlanRecord record;
  record.utime = now.utime;
  record.law = req.kind;
  record.shaper = req.shaper;
  st = plan_move(*robot_, req, record.plan, record.report);
  if (st != Status::kOk) {
    const char* where[3] = {"the start", "the goal", "a point of the path"};
    refuse(now.utime,
           std::string("no plan: ") + (record.report.failed_end >= 0 ? where[record.report.failed_end] : "the law") +
               " is not a stable equilibrium with taut cables (" + status_message(st) + ")",
           st);
    return;
  }
  // The dry run's cost is its period count: bounded before it runs.
  const double periods = (record.plan.motion.duration() + record.plan.hold_time) / record.plan.control_period;
  if (!(periods <= bounds::kMaxDryRunSteps)) {
    bounded_.fetch_add(1);
    char b[160];
    std::snprintf(b, sizeof b, "the dry run's period count %.0f is beyond its bound %.0f (a shorter T or shaper)",
                  periods, bounds::kMaxDryRunSteps);
    refuse(now.utime, b, Status::kOutOfRange);
    return;
  }
  control::CheckedMove move;
  control::check_move(*robot_, limits_, record.plan, move);
  record.check = move.report();
  record.text = move.accepted() ? "accepted" : "refused: " + refusal_text(*robot_, move.report());
  telemetry_->publish_plan(record);
  if (!move.accepted()) {
    refuse(now.utime, "the move is " + record.text, move.report().status);
    return;
  }
  if (stops_.load(std::memory_order_acquire) != stops_before) {
    refuse(now.utime, "a stop arrived while the goal was planned: the plan is dropped", Status::kWrongState);
    return;
  }
  move_ = move;
  move_law_ = req.kind;
  mailbox_.store(1, std::memory_order_release);
}

}  // namespace cdpr::host
