#include "cdpr/host/lcm/telemetry.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "cdpr/dynamics/equilibrium_analysis.hpp"
#include "cdpr/host/control/event_text.hpp"

namespace cdpr::host {

Telemetry::Telemetry() = default;
Telemetry::~Telemetry() {
  stop();
}

Error Telemetry::start(const TelemetryConfig& config, const Robot& robot) {
  config_ = config;
  robot_ = &robot;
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

void Telemetry::after_step(std::uint64_t utime, const control::WinchController& c, std::uint64_t cycle,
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
void Telemetry::push_event(const control::Event& event) {
  push(event);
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

void Telemetry::publish_refusal(std::uint64_t utime, const std::string& text, Status status) {
  cdpr::event_t e{};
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

void Telemetry::publish_note(std::uint64_t utime, const std::string& text) {
  cdpr::event_t e{};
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

// ---- the publisher thread --------------------------------------------------------------------------

template <class Msg>
void Telemetry::emit(const char* channel, std::int64_t utime, const Msg& msg) {
  const int size = msg.getEncodedSize();
  if (size > static_cast<int>(buffer_.size())) buffer_.resize(static_cast<size_t>(size));  // (a long text)
  if (msg.encode(buffer_.data(), 0, size) != size) return;
  const std::string name = config_.prefix + channel;
  if (lcm_) lcm_->publish(name, buffer_.data(), static_cast<unsigned int>(size));
  if (log_.is_open()) log_event(utime, name, size);
  published_.fetch_add(1, std::memory_order_relaxed);
}

void Telemetry::modal_at(const cdpr::setpoint_t& s) {
  // At the setpoint's pose: none before the first move (phase idle).
  if (s.utime < next_modal_us_ || s.phase == static_cast<std::int8_t>(Phase::kIdle)) return;
  next_modal_us_ = s.utime + static_cast<std::int64_t>(1e6 / config_.modal_rate_hz);
  const Robot& robot = *robot_;
  CoordinateSplit controlled = config_.controlled;
  if (controlled.n != robot.n) default_controlled_split(robot.n, controlled);
  Vec6<double> pose;
  for (int k = 0; k < 6; ++k) pose[k] = s.pose[k];
  EquilibriumAnalysis a;
  const Status st = analyse_at_controlled(robot, controlled, pose, AnalysisOptions{}, a);
  cdpr::modal_t m{};
  m.utime = s.utime;
  m.status = static_cast<std::int8_t>(st);
  m.stable = st == Status::kOk && a.modal.stable;
  m.n = static_cast<std::int8_t>(robot.n);
  if (st == Status::kOk) {
    for (int k = 0; k < 6; ++k) m.pose[k] = a.pose[k];
    m.free_count = static_cast<std::int8_t>(a.modal.lambda);
    for (int j = 0; j < a.modal.lambda; ++j) m.frequencies_hz[j] = a.modal.frequencies_hz[j];
    for (int i = 0; i < robot.n; ++i) m.tensions[i] = a.tensions[i];
  }
  emit("MODAL", m.utime, m);
}

void Telemetry::handle(const Record& r) {
  if (const auto* s = std::get_if<cdpr::setpoint_t>(&r)) {
    emit("SETPOINT", s->utime, *s);
    modal_at(*s);
    last_setpoint_ = *s;
  } else if (const auto* d = std::get_if<cdpr::drives_t>(&r)) {
    emit("DRIVES", d->utime, *d);
    if (csv_.is_open()) csv_row(*d);
  } else if (const auto* p = std::get_if<cdpr::plant_t>(&r)) {
    emit("PLANT", p->utime, *p);
  } else if (const auto* b = std::get_if<cdpr::bus_t>(&r)) {
    emit("BUS", b->utime, *b);
  } else if (const auto* e = std::get_if<control::Event>(&r)) {
    cdpr::event_t m{};
    m.utime = static_cast<std::int64_t>(e->time_us);
    m.code = static_cast<std::int16_t>(e->code);
    m.name = control::event_name(e->code);
    m.text = describe(*e, *robot_);
    m.status = static_cast<std::int8_t>(e->status);
    m.cable = static_cast<std::int8_t>(e->cable);
    m.value = e->value;
    m.limit = e->limit;
    m.at = e->at;
    if (config_.print_events && e->code != control::EventCode::kStateChanged) {
      std::printf("[%9.3f s] %s\n", m.utime * 1e-6, m.text.c_str());
      std::fflush(stdout);
    }
    emit("EVENTS", m.utime, m);
  } else if (const auto* l = std::get_if<Line>(&r)) {
    std::printf("[%9.3f s] %s\n", l->utime * 1e-6, l->text);  // always: the journal's lines
    std::fflush(stdout);
    cdpr::event_t m{};
    m.utime = static_cast<std::int64_t>(l->utime);
    m.code = 101;
    m.name = "program";
    m.text = l->text;
    m.cable = -1;
    emit("EVENTS", m.utime, m);
  }
}

// One LCM log event (LCM's format: a 28-byte big-endian header, the channel, the data) in one record
// of the log's StreamFile: a SIGKILL leaves whole events, and the log tool names a torn one.
void Telemetry::log_event(std::int64_t utime, const std::string& channel, int size) {
  std::string& e = record_;
  e.clear();
  auto be = [&e](std::uint64_t v, int bytes) {
    for (int k = bytes - 1; k >= 0; --k) e.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  be(0xEDA1DA01u, 4);
  be(static_cast<std::uint64_t>(log_events_++), 8);
  be(static_cast<std::uint64_t>(utime), 8);  // the record's own (simulated) time: a repeatable log
  be(channel.size(), 4);
  be(static_cast<std::uint64_t>(size), 4);
  e += channel;
  e.append(reinterpret_cast<const char*>(buffer_.data()), static_cast<std::size_t>(size));
  (void)log_.append(e);
}

void Telemetry::csv_row(const cdpr::drives_t& d) {
  const cdpr::setpoint_t& s = last_setpoint_;
  char cell[128];
  std::string& line = record_;
  line.clear();
  std::snprintf(cell, sizeof cell, "%.6f,%d,%d", d.utime * 1e-6, s.state, s.phase);
  line += cell;
  // Every row has the header's columns: before the bus is up (no drive data) the cable cells are nan.
  for (int i = 0; i < robot_->n; ++i) {
    if (i < d.n)
      std::snprintf(cell, sizeof cell, ",%.9f,%d,%d,%d,%.9f", s.utime == d.utime && i < s.n ? s.lengths[i] : 0.0,
                    d.target_counts[i], d.actual_counts[i], d.following_error[i], d.actual_lengths[i]);
    else
      std::snprintf(cell, sizeof cell, ",nan,nan,nan,nan,nan");
    line += cell;
  }
  line += '\n';
  (void)csv_.append(line);  // whole lines only; an error stays in output_error()
}

void Telemetry::publish_side() {
  for (;;) {
    std::variant<PlanRecord, cdpr::event_t> item;
    {
      std::lock_guard<std::mutex> lock(side_mutex_);
      if (side_.empty()) return;
      item = std::move(side_.front());
      side_.pop_front();
    }
    if (const auto* e = std::get_if<cdpr::event_t>(&item)) {
      if (config_.print_events || e->code == 101) {
        std::printf("[%9.3f s] %s\n", e->utime * 1e-6, e->text.c_str());
        std::fflush(stdout);
      }
      emit("EVENTS", e->utime, *e);
    } else {
      const PlanRecord& p = std::get<PlanRecord>(item);
      cdpr::plan_t m{};
      m.utime = static_cast<std::int64_t>(p.utime);
      m.law = law_kind_name(p.law);
      m.shaper = shaper_kind_name(p.shaper);
      m.status = static_cast<std::int8_t>(p.check.status);
      m.status_text = p.text;
      for (int k = 0; k < 6; ++k) {
        m.start[k] = p.plan.start[k];
        m.goal[k] = p.plan.goal[k];
      }
      m.duration = p.plan.motion.duration();
      m.T = p.plan.motion.law.T;
      m.alpha = p.plan.motion.law.alpha;
      m.f_min = p.report.f_min;
      m.f_max = p.report.f_max;
      m.impulses = static_cast<std::int8_t>(p.plan.motion.shaper.count);
      for (int i = 0; i < p.plan.motion.shaper.count; ++i) {
        m.impulse_t[i] = p.plan.motion.shaper.impulses[i].t;
        m.impulse_a[i] = p.plan.motion.shaper.impulses[i].a;
      }
      m.predicted_residual_ratio = p.report.predicted_residual;
      const TensionPrediction& t = p.check.tensions;
      m.free_count = static_cast<std::int8_t>(t.residual_amplitude.size());
      for (int j = 0; j < t.residual_amplitude.size(); ++j) m.residual[j] = t.residual_amplitude[j];
      m.n = static_cast<std::int8_t>(t.min_tension.size());
      for (int i = 0; i < t.min_tension.size(); ++i) {
        m.min_tension[i] = t.min_tension[i];
        m.min_tension_time[i] = t.min_tension_time[i];
      }
      emit("PLAN", m.utime, m);
    }
    side_done_.fetch_add(1);
  }
}

void Telemetry::run() {
  run_at_normal_priority("cdpr-publisher");  // never the control thread's SCHED_FIFO
  Record r;
  for (;;) {
    publish_side();
    bool any = false;
    for (int k = 0; k < 256 && ring_->pop(r); ++k) {
      handle(r);
      any = true;
    }
    if (!any) {
      (void)log_.flush_if_due();  // at least once a second: a SIGKILL loses at most the last second
      (void)csv_.flush_if_due();
      if (!running_.load() && ring_->empty()) {
        publish_side();
        return;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
}

}  // namespace cdpr::host
