#include "cdpr/host/estimation/oscillation_record.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "cdpr/host/io/atomic_file.hpp"

namespace cdpr::host {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

// A number, or NaN/Inf spelled as such ("nan", "inf"): those parse and check_record() names them.
bool to_number(const std::string& cell, double& v) {
  if (cell.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size() && errno != ERANGE;
}

Error bad(std::string message) {
  return make_error(Status::kInvalidArgument, std::move(message));
}

}  // namespace

Result<OscillationRecord> parse_record_csv(const std::string& text) {
  // Every writer of ours ends each record with its newline in one write: a last line without one was
  // cut short (a writer killed mid-line, a full disk) and its last number may be a prefix of the real one.
  const std::size_t last_newline = text.find_last_of('\n');
  if (!trim(last_newline == std::string::npos ? text : text.substr(last_newline + 1)).empty())
    return bad(
        fmt::format("line {} (the last): no newline at its end: a torn record (the writer was killed or the "
                    "disk was full); delete that line to read the rest",
                    std::count(text.begin(), text.end(), '\n') + 1));
  OscillationRecord r;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::vector<std::vector<double>> rows;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> cells = split(t);
    if (!header) {
      if (cells.size() < 2) {
        return bad(fmt::format("line {}: the header needs a time column and at least one channel", line_no));
      }
      double dummy;
      if (to_number(cells[0], dummy)) {
        return bad(fmt::format("line {}: the first row must be a header (names of time and channels), found numbers",
                               line_no));
      }
      for (std::size_t c = 1; c < cells.size(); ++c)
        r.names.push_back(cells[c].empty() ? fmt::format("channel {}", c) : cells[c]);
      header = true;
      continue;
    }
    if (cells.size() != r.names.size() + 1) {
      return bad(fmt::format("line {} (row {}): {} cells, the header has {}", line_no, rows.size() + 1, cells.size(),
                             r.names.size() + 1));
    }
    std::vector<double> row(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c)
      if (!to_number(cells[c], row[c])) {
        return bad(fmt::format("line {} (row {}), {}: '{}' is not a number", line_no, rows.size() + 1,
                               c == 0 ? std::string("time") : "channel " + r.names[c - 1], cells[c]));
      }
    rows.push_back(std::move(row));
  }
  if (!header) {
    return bad("no header row: the file is empty");
  }
  const int n = static_cast<int>(rows.size());
  r.t.resize(n);
  r.y.resize(n, static_cast<Eigen::Index>(r.names.size()));
  for (int k = 0; k < n; ++k) {
    r.t[k] = rows[k][0];
    for (std::size_t c = 0; c < r.names.size(); ++c) r.y(k, c) = rows[k][c + 1];
  }
  return r;
}

Result<OscillationRecord> read_record_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) {
    return bad(path + ": cannot open");
  }
  std::stringstream ss;
  ss << f.rdbuf();
  Result<OscillationRecord> record = parse_record_csv(ss.str());
  if (!record) return bad(path + ": " + record.error().message);
  return record;
}

Error write_record_csv(const std::string& path, const OscillationRecord& record) {
  std::ostringstream f;
  f << "t";
  for (const std::string& n : record.names) f << "," << n;
  f << "\n";
  for (int k = 0; k < record.samples(); ++k) {
    f << fmt::format("{:.6f}", record.t[k]);
    for (int c = 0; c < record.channels(); ++c) f << fmt::format(",{:.9g}", record.y(k, c));
    f << "\n";
  }
  return write_file_atomic(path, f.str());  // whole or not at all; ENOSPC and EIO named
}

Error check_record(const OscillationRecord& r) {
  const int n = r.samples();
  if (r.channels() < 1) return bad("the record has no channel besides time");
  if (static_cast<int>(r.y.rows()) != n || static_cast<int>(r.names.size()) != r.channels())
    return bad("the record's time, channels and names differ in size");
  if (n < kMinRecordSamples)
    return bad(fmt::format("the record is too short: {} samples, at least {} are needed", n, kMinRecordSamples));
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(r.t[k])) return bad(fmt::format("row {}: the time is not finite", k + 1));
    for (int c = 0; c < r.channels(); ++c)
      if (!std::isfinite(r.y(k, c)))
        return bad(fmt::format("row {}, channel {}: the sample is not finite", k + 1, r.names[c]));
  }
  for (int k = 1; k < n; ++k)
    if (!(r.t[k] > r.t[k - 1]))
      return bad(
          fmt::format("row {}: the time {:.9g} s does not increase (row {}: {:.9g} s)", k + 1, r.t[k], k, r.t[k - 1]));
  // A uniform rate: motion-capture exports are; the estimators need it (resample otherwise).
  const double h = r.sample_period();
  for (int k = 1; k < n; ++k)
    if (std::fabs((r.t[k] - r.t[k - 1]) - h) > 0.01 * h)
      return bad(
          fmt::format("row {}: the time step {:.6g} s differs from the mean {:.6g} s by more than 1 % (the estimators "
                      "need a uniform sampling rate: resample the record)",
                      k + 1, r.t[k] - r.t[k - 1], h));
  for (int c = 0; c < r.channels(); ++c) {
    const Eigen::VectorXd col = r.y.col(c);
    const double mean = col.mean();
    const double spread = (col.array() - mean).abs().maxCoeff();
    if (!(spread > 1e-12 * std::fmax(1.0, std::fabs(mean))))
      return bad(fmt::format("channel {} is constant ({:.9g}): it carries no oscillation (drop the column)", r.names[c],
                             mean));
  }
  return Error::ok();
}

}  // namespace cdpr::host
