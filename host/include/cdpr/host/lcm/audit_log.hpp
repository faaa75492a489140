// The audit log of commands (--audit FILE): one line per command the listener decides on (who,
// what, when, taken or refused and why) and per answer the controller gives, in the file and in the
// journal (stdout, "audit: ..."). Each line is one write(2) on an O_APPEND descriptor: a SIGKILL or
// a second writer never leaves a torn or interleaved line. When the file passes `max_bytes` it is
// rotated (FILE -> FILE.1 -> ... FILE.<keep>, the oldest dropped) and a new one begun. Lines of
// unknown senders (a flood) are under the listener's rate limit like its refusal events; every line
// of a known key is written.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>

#include "cdpr/host/error.hpp"

namespace cdpr::host {

class AuditLog {
 public:
  AuditLog() = default;
  ~AuditLog();
  AuditLog(const AuditLog&) = delete;
  AuditLog& operator=(const AuditLog&) = delete;

  // Opens (appends to) `path`, mode 0640; "" = the journal only.
  Error open(const std::string& path, std::uint64_t max_bytes = 4u << 20, int keep = 4);
  // One line: the wall-clock time (UTC, ms) is put first. Any thread.
  void write(const std::string& line);
  const std::string& path() const { return path_; }
  std::uint64_t lines() const { return lines_; }

 private:
  void rotate();
  std::mutex mutex_;
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0, max_bytes_ = 0, lines_ = 0;
  int keep_ = 4;
};

}  // namespace cdpr::host
