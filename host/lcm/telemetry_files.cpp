// Telemetry's files: the LCM log (each event stamped with the record's own time: a repeatable log of
// a simulation) and the CSV of the drives, each written in whole records (host/io).
#include <cstdio>

#include "cdpr/host/lcm/telemetry.hpp"

namespace cdpr::host {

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

}  // namespace cdpr::host
