// Telemetry's publisher thread: records from the ring to LCM (signed where the type is), the log and
// the CSV, the side queue (plans, events, lines), the model at the setpoint (MODAL) at its own rate.
#include "cdpr/host/lcm/telemetry.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <type_traits>

#include "cdpr/host/control/event_text.hpp"
#include "cdpr/host/lcm/modal_message.hpp"

namespace cdpr::host {

// ---- the publisher thread --------------------------------------------------------------------------

namespace {
// Whether an LCM type is signed (its .lcm declares SIGNATURE_BYTES and ends with the signed trailer).
template <class Msg, class = void>
struct is_signed : std::false_type {};
template <class Msg>
struct is_signed<Msg, std::void_t<decltype(Msg::SIGNATURE_BYTES)>> : std::true_type {};
}  // namespace

template <class Msg>
void Telemetry::emit(const char* channel, std::int64_t utime, const Msg& msg) {
  const int size = msg.getEncodedSize();
  if (size > static_cast<int>(buffer_.size())) buffer_.resize(static_cast<size_t>(size));  // (a long text)
  if (msg.encode(buffer_.data(), 0, size) != size) return;
  const std::string name = config_.prefix + channel;
  if constexpr (is_signed<Msg>::value) {
    if (signer_) signer_->sign(name, buffer_.data(), size);
  }
  if (lcm_) lcm_->publish(name, buffer_.data(), static_cast<unsigned int>(size));
  if (log_.is_open()) log_event(utime, name, size);
  published_.fetch_add(1, std::memory_order_relaxed);
}

void Telemetry::modal_at(const cdpr::setpoint_t& s) {
  // At the setpoint's pose: none before the first move (phase idle).
  if (s.utime < next_modal_us_ || s.phase == static_cast<std::int8_t>(Phase::kIdle)) return;
  next_modal_us_ = s.utime + static_cast<std::int64_t>(1e6 / config_.modal_rate_hz);
  const cdpr::modal_t m = modal_message(*robot_, config_.controlled, s);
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
  } else if (const auto* t = std::get_if<TaggedEvent>(&r)) {
    publish_event(*t);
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

// A controller event, once unbound or once per booked command it answers (each operator's
// cdpr-command gets its own signed answer).
void Telemetry::publish_event(const TaggedEvent& t) {
  const control::Event* e = &t.event;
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
  AnswerTo to[8];
  const int n = answers_ && t.delivered > 0 ? answers_->bind(*e, t.delivered, to, 8) : 0;
  if (n == 0) emit("EVENTS", m.utime, m);
  for (int k = 0; k < n; ++k) {
    fill(to[k], m);
    emit("EVENTS", m.utime, m);
    if (audit_) {
      char b[64];
      std::snprintf(b, sizeof b, "sender %016llx #%lld: ", static_cast<unsigned long long>(to[k].sender),
                    static_cast<long long>(to[k].counter));
      audit_->write(std::string(b) + "answered by the controller: " + m.text);
    }
  }
}

// One LCM log event (LCM's format: a 28-byte big-endian header, the channel, the data) in one record
// of the log's StreamFile: a SIGKILL leaves whole events, and the log tool names a torn one.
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
      m.sender = p.answer.sender;
      m.counter = p.answer.counter;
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
