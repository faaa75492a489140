// Telemetry: what the control thread reports, published over LCM and/or written to the program's
// own LCM log, from a thread of its own.
//
// The control thread only pushes plain records (the generated message structs with fixed arrays,
// and control::Event) into a lock-free ring: no heap, no lock, no I/O in the cycle. The publisher
// thread turns events into words, computes the model's natural frequencies at the current setpoint
// (MODAL, 10 Hz of the records' own time), encodes every message into one buffer allocated at
// start, and calls publish(channel, buffer, size) (LCM 1.3.1's publish(channel, const T*) allocates
// at every call) and/or writes it to the log stamped with the record's time, so a simulation's log
// is byte-for-byte repeatable. Records the publisher cannot keep up with are dropped and counted
// (real time), or the control thread waits for room (block_when_full: a simulation run as fast as
// possible, whose log must not depend on the machine's speed).
//
// Channels: prefix + SETPOINT, DRIVES, PLANT, MODAL, PLAN, EVENTS, BUS (and COMMAND, taken by the
// CommandListener). The simulation's prefix is CDPR_SIM_, the controller's CDPR_: a simulation never
// drives a real robot by mistake.
#pragma once

#include <cstdio>

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <pthread.h>
#include <sched.h>

#include "cdpr/bus_t.hpp"
#include "cdpr/control/latency_histogram.hpp"
#include "cdpr/control/winch_controller.hpp"
#include "cdpr/drives_t.hpp"
#include "cdpr/event_t.hpp"
#include "cdpr/modal_t.hpp"
#include "cdpr/motion/planner.hpp"
#include "cdpr/plan_t.hpp"
#include "cdpr/plant_t.hpp"
#include "cdpr/setpoint_t.hpp"
#include "cdpr/host/auth/identity.hpp"
#include "cdpr/host/error.hpp"
#include "cdpr/host/io/atomic_file.hpp"
#include "cdpr/host/lcm/audit_log.hpp"
#include "cdpr/host/control/plan_record.hpp"
#include "cdpr/host/lcm/command_answer.hpp"
#include "cdpr/host/lcm/spsc_ring.hpp"

namespace cdpr::host {

// The calling thread at normal priority (SCHED_OTHER, nice 0), set explicitly: the LCM, planner and
// publisher threads start from the control thread's process, which may be SCHED_FIFO; only the
// control thread is real time. `name` (at most 15 characters) names the thread (ps, top, /proc). 0, or
// the errno.
inline int run_at_normal_priority(const char* name) {
  pthread_setname_np(pthread_self(), name);
  sched_param sp{};
  sp.sched_priority = 0;
  return pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
}

inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";
inline constexpr const char* kSimulationPrefix = "CDPR_SIM_";
inline constexpr const char* kControllerPrefix = "CDPR_";

struct TelemetryConfig {
  std::string url = kDefaultLcmUrl;  // "" = no LCM
  std::string prefix = kSimulationPrefix;
  std::string log_path;  // "" = no log
  // "" = none: one row per DRIVES record (the telemetry rate; --telemetry-rate = the control rate
  // gives every cycle): time, controller state, per cable the commanded length, target and actual
  // counts, following error, actual length. Written by the publisher thread, never by the cycle.
  std::string csv_path;
  // Replace an existing log or CSV (--overwrite); otherwise start() refuses one.
  bool overwrite = false;
  bool block_when_full = false;      // wait for room instead of dropping (simulation, not real time)
  bool print_events = false;         // events also to stdout, one line each
  double telemetry_rate_hz = 100.0;  // SETPOINT, DRIVES, PLANT
  double modal_rate_hz = 10.0;       // MODAL
  double control_period = 1e-3;      // s, to decimate to the telemetry rate
  double bus_load = 0.0;             // the configured cyclic load, for BUS
  CoordinateSplit controlled;        // MODAL's held coordinates (the program's --controlled; n = 0: default)
  // Commands (the CommandListener on this LCM): the key files of the senders whose commands are
  // taken (--command-key), whether unauthenticated ones are (--insecure-commands), and whether no
  // key means insecure (a simulation).
  std::vector<std::string> command_keys;
  bool insecure_commands = false, insecure_without_key = false;
  // The program's identity (--identity FILE, cdpr keygen --controller): it signs NONCE, EVENTS and
  // PLAN, and commands are bound to it. "" = a new one at every start (said at start: operators
  // cannot pin it across restarts).
  std::string identity_path;
  // Who may command it and what each may do (--operators FILE, reloaded on SIGHUP with the
  // --command-key files), and where every command is recorded (--audit FILE; "" the journal only).
  std::string operators_path, audit_path;
};

class Telemetry {
 public:
  Telemetry();
  ~Telemetry();
  Telemetry(const Telemetry&) = delete;
  Telemetry& operator=(const Telemetry&) = delete;

  // Set-up (allocates): opens LCM (unless the URL is empty), the log and the CSV, starts the publisher.
  // An Error naming what could not be opened.
  Error start(const TelemetryConfig& config, const Robot& robot);
  // Publishes what is queued, then stops the publisher.
  void stop();

  // ---- the control thread (no heap, no lock) -----------------------------------------------------
  // After each step: SETPOINT and DRIVES at the telemetry rate, BUS at 1 Hz. `cycle` counts steps.
  void after_process(std::uint64_t utime, const control::WinchController& controller, std::uint64_t cycle,
                     std::uint64_t late_cycles = 0);
  // The real-time clock's latency record, summarised into BUS (null: none, a simulated clock).
  void set_cycle_latency(const control::CycleLatency* latency) { latency_ = latency; }
  // Whether this cycle is one of the telemetry rate's (for the simulation's PLANT record).
  bool telemetry_cycle(std::uint64_t cycle) const { return cycle % decimation_ == 0; }
  void push_plant(const cdpr::plant_t& plant);
  // `delivered`: the last command serial the cycle took before this event (CommandListener::delivered()).
  void push_event(const control::Event& event, std::uint32_t delivered = 0);
  // A line of the program's (the runner's way out, ...): printed and published (EVENTS, code 101) by
  // the publisher thread, so that a stalled stdout never stalls the cycle. Truncated to kLineBytes.
  void push_line(std::uint64_t utime, const char* text);

  // ---- other threads --------------------------------------------------------------------------------
  void publish_plan(const PlanRecord& plan);
  // A refusal by the program (not the controller): an EVENTS message with code 100, naming the
  // command it answers.
  void publish_refusal(std::uint64_t utime, const std::string& text, Status status, const AnswerTo& to = {});
  // A note of the program (a command taken, ...): an EVENTS message with code 101, and a line.
  void publish_note(std::uint64_t utime, const std::string& text, const AnswerTo& to = {});
  // The commands the controller's events answer (the CommandListener's book); null: none.
  void set_answers(AnswerBook* book) { answers_ = book; }
  // Where the controller's answers to commands are recorded too (the listener's audit log); null: none.
  void set_audit(AuditLog* audit) { audit_ = audit; }
  // What signs NONCE, EVENTS and PLAN (made at start from identity_path, or a new identity).
  auth::Signer* signer() { return signer_.get(); }
  bool identity_ephemeral() const { return identity_ephemeral_; }
  // Blocks until everything queued so far is published (a deterministic order before a run starts).
  void flush();

  lcm::LCM* lcm() { return lcm_ ? lcm_.get() : nullptr; }
  const std::string& prefix() const { return config_.prefix; }
  const TelemetryConfig& config() const { return config_; }
  std::uint64_t dropped() const { return dropped_.load(); }
  std::uint64_t published() const { return published_.load(); }
  std::uint64_t waits() const { return waits_; }  // times the control thread waited for room
  // After stop(): the first write error of the log or the CSV (a full disk, EIO), naming the file.
  Error output_error() const;

 private:
  static constexpr std::size_t kLineBytes = 160;
  struct Line {
    std::uint64_t utime = 0;
    char text[kLineBytes] = {};
  };
  struct TaggedEvent {
    control::Event event;
    std::uint32_t delivered = 0;
  };
  using Record = std::variant<cdpr::setpoint_t, cdpr::drives_t, cdpr::plant_t, cdpr::bus_t, TaggedEvent, Line>;
  static constexpr std::size_t kRing = 8192;
  void push(const Record& r);
  void run();
  template <class Msg>
  void emit(const char* channel, std::int64_t utime, const Msg& msg);
  void handle(const Record& r);
  void modal_at(const cdpr::setpoint_t& s);
  void publish_side();
  void publish_event(const TaggedEvent& e);

  TelemetryConfig config_;
  const Robot* robot_ = nullptr;
  const control::CycleLatency* latency_ = nullptr;
  std::unique_ptr<lcm::LCM> lcm_;
  std::unique_ptr<auth::Signer> signer_;
  bool identity_ephemeral_ = true;
  AnswerBook* answers_ = nullptr;
  AuditLog* audit_ = nullptr;
  // The log and the CSV: whole records, flushed at least once a second (host/io).
  StreamFile log_, csv_;
  std::string record_;  // one record being formatted (the publisher thread's)
  void log_event(std::int64_t utime, const std::string& channel, int size);
  cdpr::setpoint_t last_setpoint_{};  // the SETPOINT pushed with each DRIVES, for the CSV row
  void csv_row(const cdpr::drives_t& d);
  std::int64_t log_events_ = 0;
  std::unique_ptr<SpscRing<Record, kRing>> ring_;
  std::vector<std::uint8_t> buffer_;
  std::uint64_t decimation_ = 10;
  std::int64_t next_modal_us_ = 0;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> dropped_{0}, published_{0};
  std::uint64_t waits_ = 0;
  // Plans and refusals from other threads (not the cycle): a plain locked queue.
  std::mutex side_mutex_;
  std::deque<std::variant<PlanRecord, cdpr::event_t>> side_;
  std::atomic<std::uint64_t> side_pushed_{0}, side_done_{0};
};

}  // namespace cdpr::host
