#include "cdpr/host/lcm/audit_log.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace cdpr::host {

AuditLog::~AuditLog() {
  if (fd_ >= 0) ::close(fd_);
}

Error AuditLog::open(const std::string& path, std::uint64_t max_bytes, int keep) {
  std::lock_guard<std::mutex> lock(mutex_);
  path_ = path;
  max_bytes_ = max_bytes;
  keep_ = keep < 1 ? 1 : keep;
  if (path.empty()) return Error::ok();
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0640);
  if (fd_ < 0) return make_error(Status::kIoError, path + " (--audit): cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    return make_error(Status::kInvalidArgument, path + " (--audit): not a regular file");
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  return Error::ok();
}

void AuditLog::rotate() {
  for (int k = keep_ - 1; k >= 1; --k)
    ::rename((path_ + "." + std::to_string(k)).c_str(), (path_ + "." + std::to_string(k + 1)).c_str());
  ::rename(path_.c_str(), (path_ + ".1").c_str());
  ::close(fd_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0640);
  size_ = 0;
}

void AuditLog::write(const std::string& line) {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  std::tm tm{};
  gmtime_r(&ts.tv_sec, &tm);
  char when[96];
  std::snprintf(when, sizeof when, "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<long>(ts.tv_nsec / 1000000 % 1000));
  const std::string text = when + line + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  std::printf("audit: %s", text.c_str());  // the journal
  std::fflush(stdout);
  ++lines_;
  if (fd_ < 0) return;
  if (size_ + text.size() > max_bytes_) rotate();
  if (fd_ < 0) return;
  const ssize_t n = ::write(fd_, text.data(), text.size());  // one write: a whole line or nothing
  if (n > 0) size_ += static_cast<std::uint64_t>(n);
}

}  // namespace cdpr::host
