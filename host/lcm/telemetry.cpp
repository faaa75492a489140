#include "cdpr/host/lcm/telemetry.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <type_traits>

#include "cdpr/host/control/event_text.hpp"

namespace cdpr::host {

Telemetry::Telemetry() = default;
Telemetry::~Telemetry() {
  stop();
}

Error Telemetry::start(const TelemetryConfig& config, const Robot& robot) {
  config_ = config;
  robot_ = &robot;
  if (!config.identity_path.empty()) {
    auto id = auth::load_identity(config.identity_path);
    if (!id.ok()) return make_error(id.error().status, "--identity: " + id.error().message);
    signer_ = std::make_unique<auth::Signer>(*id);
    identity_ephemeral_ = false;
  } else {
    signer_ = std::make_unique<auth::Signer>(auth::ephemeral_identity());
    identity_ephemeral_ = true;
  }
  if (!(config.telemetry_rate_hz > 0.0) || !(config.control_period > 0.0) || !(config.modal_rate_hz > 0.0)) {
    return make_error(Status::kInvalidArgument, "telemetry: rates and the control period must be positive");
  }
  const double every = 1.0 / (config.telemetry_rate_hz * config.control_period);
  decimation_ = every < 1.0 ? 1 : static_cast<std::uint64_t>(std::llround(every));
  if (!config.url.empty()) {
    lcm_ = std::make_unique<lcm::LCM>(config.url);
    if (!lcm_->good()) {
      lcm_.reset();
      // udpm: no multicast route or interface yet (the network comes up later at boot): transient.
      return make_error(
          config.url.rfind("udpm://", 0) == 0 ? Status::kUnavailable : Status::kInvalidArgument,
          "LCM: cannot open " + config.url +
              " (on a machine whose loopback has no multicast, run inside a network namespace, or use memq://)");
    }
  }
  // Never the previous run's files replaced silently (an automatic restart would erase a failed run's
  // log): an existing file is refused unless --overwrite.
  if (!config.log_path.empty())
    if (Error e = log_.open(config.log_path, config.overwrite, "the LCM log")) return e;
  if (!config.csv_path.empty()) {
    if (Error e = csv_.open(config.csv_path, config.overwrite, "the CSV")) return e;
    std::string header = "t_s,state,phase";
    for (int i = 0; i < robot.n; ++i) {
      const std::string c = robot.cables[i].name;
      header += ",length_cmd_" + c + ",target_counts_" + c + ",actual_counts_" + c + ",following_error_counts_" + c +
                ",actual_length_" + c;
    }
    if (Error e = csv_.append(header + "\n")) return e;
  }
  ring_ = std::make_unique<SpscRing<Record, kRing>>();
  buffer_.assign(1 << 16, 0);
  next_modal_us_ = 0;
  running_ = true;
  thread_ = std::thread([this] { run(); });
  return Error::ok();
}

void Telemetry::stop() {
  if (!thread_.joinable()) return;
  running_ = false;
  thread_.join();
  (void)log_.close();  // flushed and fsync'ed; an error stays in output_error()
  (void)csv_.close();
}

Error Telemetry::output_error() const {
  if (log_.error()) return log_.error();
  return csv_.error();
}

// ---- the control thread ----------------------------------------------------------------------------

void Telemetry::push(const Record& r) {
  if (ring_->push(r)) return;
  if (!config_.block_when_full) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  while (!ring_->push(r)) {  // a simulation waits for the publisher: the log must not depend on speed
    ++waits_;
    std::this_thread::yield();
  }
}

namespace {
void put(const control::LatencySummary& s, double* out) {
  out[0] = s.min_us;
  out[1] = s.mean_us;
  out[2] = s.p99_us;
  out[3] = s.p999_us;
  out[4] = s.max_us;
}
// Once a second: two walks of the fixed bins (bounded), in the control thread, no heap.
void fill_latency(const control::CycleLatency& l, cdpr::bus_t& b) {
  const control::LatencySummary wake = l.wake.summary();
  b.latency_cycles = static_cast<std::int64_t>(wake.count);
  put(wake, b.wake_latency_us);
  put(l.step.summary(), b.step_time_us);
}
}  // namespace

void Telemetry::after_process(std::uint64_t utime, const control::WinchController& c, std::uint64_t cycle,
                              std::uint64_t late_cycles) {
  const std::int64_t t = static_cast<std::int64_t>(utime);
  const int n = c.master().state() == bus::MasterState::kIdle ? 0 : static_cast<int>(c.commanded_lengths().size());
  if (telemetry_cycle(cycle)) {
    cdpr::setpoint_t s{};
    s.utime = t;
    s.state = static_cast<std::int8_t>(c.state());
    s.phase = static_cast<std::int8_t>(c.setpoint().phase);
    s.move_time = c.move_time();
    for (int k = 0; k < 6; ++k) {
      s.pose[k] = c.setpoint().pose[k];
      s.pose_rate[k] = c.setpoint().pose_rate[k];
    }
    s.n = static_cast<std::int8_t>(n);
    for (int i = 0; i < n; ++i) {
      s.lengths[i] = c.commanded_lengths()[i];
      s.length_rates[i] = i < c.setpoint().length_rates.size() ? c.setpoint().length_rates[i] : 0.0;
      s.tensions[i] = i < c.setpoint().tensions.size() ? c.setpoint().tensions[i] : 0.0;
    }
    push(s);
    const bus::DriveMaster& m = c.master();
    cdpr::drives_t d{};
    d.utime = t;
    d.master_state = static_cast<std::int8_t>(m.state());
    d.fault_cause = static_cast<std::int8_t>(m.fault().cause);
    d.fault_drive = static_cast<std::int8_t>(m.fault().drive);
    d.fault_detail = static_cast<std::int32_t>(m.fault().detail);
    d.n = static_cast<std::int8_t>(n);
    for (int i = 0; i < n; ++i) {
      const bus::DriveStatus& ds = m.drive(i);
      d.state[i] = static_cast<std::int8_t>(ds.state);
      d.statusword[i] = static_cast<std::int16_t>(ds.statusword);
      d.actual_counts[i] = ds.actual_counts;
      d.target_counts[i] = ds.target_counts;
      d.following_error[i] = static_cast<std::int32_t>(static_cast<std::int64_t>(ds.target_counts) - ds.actual_counts);
      d.actual_lengths[i] = m.actual_length(i);
    }
    push(d);
  }
  const std::uint64_t per_second = static_cast<std::uint64_t>(std::llround(1.0 / config_.control_period));
  if (cycle % (per_second > 0 ? per_second : 1) == 0) {
    const bus::MasterCounters& k = c.master().counters();
    cdpr::bus_t b{};
    b.utime = t;
    b.load = config_.bus_load;
    b.rate_hz = 1.0 / config_.control_period;
    b.cycles = static_cast<std::int64_t>(cycle);
    b.late_cycles = static_cast<std::int64_t>(late_cycles);
    b.syncs = k.syncs;
    b.ignored_frames = k.ignored_frames;
    b.error_frames = k.error_frames;
    b.unexpected_sdo = k.unexpected_sdo;
    b.dropped_records = static_cast<std::int64_t>(dropped_.load(std::memory_order_relaxed));
    b.dropped_events = c.dropped_events();
    if (latency_) fill_latency(*latency_, b);
    push(b);
  }
}

void Telemetry::push_plant(const cdpr::plant_t& plant) {
  push(plant);
}
void Telemetry::push_event(const control::Event& event, std::uint32_t delivered) {
  push(TaggedEvent{event, delivered});
}

void Telemetry::push_line(std::uint64_t utime, const char* text) {
  Line line;
  line.utime = utime;
  std::snprintf(line.text, sizeof line.text, "%s", text);
  push(line);
}

// ---- other threads ---------------------------------------------------------------------------------

void Telemetry::publish_plan(const PlanRecord& plan) {
  std::lock_guard<std::mutex> lock(side_mutex_);
  side_.emplace_back(plan);
  side_pushed_.fetch_add(1);
}

void Telemetry::publish_refusal(std::uint64_t utime, const std::string& text, Status status, const AnswerTo& to) {
  cdpr::event_t e{};
  fill(to, e);
  e.utime = static_cast<std::int64_t>(utime);
  e.code = 100;
  e.name = "command refused";
  e.text = text;
  e.status = static_cast<std::int8_t>(status);
  e.cable = -1;
  std::lock_guard<std::mutex> lock(side_mutex_);
  side_.emplace_back(e);
  side_pushed_.fetch_add(1);
}

void Telemetry::publish_note(std::uint64_t utime, const std::string& text, const AnswerTo& to) {
  cdpr::event_t e{};
  fill(to, e);
  e.utime = static_cast<std::int64_t>(utime);
  e.code = 101;
  e.name = "program";
  e.text = text;
  e.cable = -1;
  std::lock_guard<std::mutex> lock(side_mutex_);
  side_.emplace_back(e);
  side_pushed_.fetch_add(1);
}

void Telemetry::flush() {
  while (side_done_.load() < side_pushed_.load() || !ring_->empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

}  // namespace cdpr::host
