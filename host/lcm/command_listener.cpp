#include "cdpr/host/lcm/command_listener.hpp"

#include <cstdint>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "cdpr/command_t.hpp"
#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/statics/hanging_guess.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/control/event_text.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"

namespace cdpr::host {
namespace {

}  // namespace

CommandListener::~CommandListener() { stop(); }

bool CommandListener::start(Telemetry& telemetry, const Robot& robot, const control::StepLimits& limits,
                            const MoveDefaults& defaults, std::string& error) {
  if (!telemetry.lcm()) {
    error = "commands need LCM (no --lcm-url)";
    return false;
  }
  telemetry_ = &telemetry;
  robot_ = &robot;
  limits_ = limits;
  defaults_ = defaults;
  subscription_ = telemetry.lcm()->subscribe(telemetry.prefix() + "COMMAND", &CommandListener::on_message, this);
  if (!subscription_) {
    error = "LCM: cannot subscribe to " + telemetry.prefix() + "COMMAND";
    return false;
  }
  subscription_->setQueueCapacity(16);  // commands are rare: a full queue means a flood, refuse it
  running_ = true;
  thread_ = std::thread([this] { run(); });
  return true;
}

void CommandListener::stop() {
  if (!thread_.joinable()) return;
  running_ = false;
  thread_.join();
  if (telemetry_ && telemetry_->lcm() && subscription_) telemetry_->lcm()->unsubscribe(subscription_);
  subscription_ = nullptr;
}

void CommandListener::run() {
  while (running_.load()) telemetry_->lcm()->handleTimeout(20);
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
  if (mailbox_.load(std::memory_order_acquire) == 1) {
    if (c.submit(move_) == Status::kOk) submitted_.fetch_add(1, std::memory_order_relaxed);  // else the controller's own event
    mailbox_.store(0, std::memory_order_release);
  }
  const int command = command_.exchange(0, std::memory_order_acq_rel);
  switch (command) {
    case cdpr::command_t::STOP: c.stop_move(); break;
    case cdpr::command_t::QUICK_STOP: c.quick_stop(); break;
    case cdpr::command_t::RESET: c.reset_fault(); break;
    case cdpr::command_t::SHUTDOWN: c.shutdown(); break;
    default: break;
  }
}

// ---- the listener's thread -------------------------------------------------------------------------

void CommandListener::refuse(std::uint64_t utime, const std::string& why, Status status) {
  refused_.fetch_add(1);
  telemetry_->publish_refusal(utime, "command refused: " + why, status);
}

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
    if (cmd.command < cdpr::command_t::STOP || cmd.command > cdpr::command_t::SHUTDOWN) {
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
  CoordinateSplit controlled;
  if (default_controlled_split(cables, controlled) != Status::kOk) {
    why = "no controlled coordinates for " + std::to_string(cables) + " cables";
    return Status::kInvalidArgument;
  }
  req = defaults.request(Vec6<double>::Zero(), goal, controlled);
  if (!cmd.law.empty() && !parse_law(cmd.law, req.kind)) {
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

void CommandListener::on_message(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  received_.fetch_add(1);
  const Snapshot now = read_snapshot();
  cdpr::command_t cmd;
  MoveRequest req;
  std::string why;
  const Status decoded = decode_command(rbuf->data, static_cast<int>(rbuf->data_size), robot_->n, defaults_, cmd, req, why);
  if (decoded != Status::kOk) {
    refuse(now.utime, why, decoded);
    return;
  }
  if (cmd.command != cdpr::command_t::MOVE) {
    command_.store(cmd.command, std::memory_order_release);
    return;
  }
  // A goal: validated (above), planned from where the winches are, checked.
  if (now.state != control::ControllerState::kHolding || now.pending || mailbox_.load() != 0) {
    refuse(now.utime,
           std::string("the controller is ") + control::controller_state_name(now.state) +
               (now.pending || mailbox_.load() != 0 ? " with a move pending" : "") + ": a goal is taken only when holding",
           Status::kWrongState);
    return;
  }
  // From the equilibrium at the winches' lengths (the last streamed pose is the guess).
  VecN<double> lengths(now.n);
  for (int i = 0; i < now.n; ++i) lengths[i] = now.lengths[i];
  Vec6<double> guess;
  for (int k = 0; k < 6; ++k) guess[k] = now.pose[k];
  EquilibriumAnalysis here;
  Status st = guess.norm() > 0.0 ? analyse_at_lengths(*robot_, lengths, guess, AnalysisOptions{}, here) : Status::kNoConvergence;
  if (st != Status::kOk && hanging_pose_guess(*robot_, lengths, guess) == Status::kOk)  // no pose known: from the lengths alone
    st = analyse_at_lengths(*robot_, lengths, guess, AnalysisOptions{}, here);
  if (st != Status::kOk) {
    refuse(now.utime, std::string("no equilibrium at the winches' lengths to start from: ") + status_message(st), st);
    return;
  }
  req.from = here.pose;
  if (null_move(req.from, req.to, req.controlled)) {
    refuse(now.utime, "nothing to do: the goal's controlled coordinates are where the platform is", Status::kInvalidArgument);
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
  control::CheckedMove move;
  control::check_move(*robot_, limits_, record.plan, move);
  record.check = move.report();
  record.text = move.accepted() ? "accepted" : "refused: " + refusal_text(*robot_, move.report());
  telemetry_->publish_plan(record);
  if (!move.accepted()) {
    refuse(now.utime, "the move is " + record.text, move.report().status);
    return;
  }
  move_ = move;
  mailbox_.store(1, std::memory_order_release);
}

}  // namespace cdpr::host
