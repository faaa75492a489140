#include "cdpr/host/io/bounded_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace cdpr::host {
namespace {

std::string mode_text(unsigned mode) {
  char b[8];
  std::snprintf(b, sizeof b, "%04o", mode & 07777u);
  return b;
}

const char* kind_of(mode_t m) {
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISDIR(m)) return "a directory";
  return "not a regular file";
}

// The checks on the open file's status, before a byte is read: "" when it passes.
std::string refusal(const struct stat& st, const FileRules& rules) {
  if (!S_ISREG(st.st_mode)) return std::string(kind_of(st.st_mode)) + ", not a regular file";
  if (rules.owner_checked && st.st_uid != ::geteuid() && st.st_uid != 0)
    return "owned by uid " + std::to_string(st.st_uid) + ", neither this user (uid " + std::to_string(::geteuid()) +
           ") nor root: its owner could change it (chown it)";
  if ((st.st_mode & 07777u & ~rules.max_mode) != 0)
    return "mode " + mode_text(st.st_mode) + " is more open than " + mode_text(rules.max_mode) +
           ": others could read or change it (chmod " + mode_text(rules.max_mode & 0600u) + ")";
  if (st.st_size > rules.max_bytes)
    return std::to_string(static_cast<long long>(st.st_size)) + " bytes, more than the " +
           std::to_string(rules.max_bytes) + " such a file can hold";
  return "";
}

}  // namespace

Result<std::string> read_bounded_file(const std::string& path, const FileRules& rules, const char* what) {
  const std::string name = path + " (" + what + ")";
  // O_NONBLOCK: opening a FIFO with no writer, or a device, must not block; O_NOCTTY: a terminal
  // given as the file never becomes the controlling one.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return make_error(Status::kInvalidArgument, name + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    return make_error(Status::kInvalidArgument, name + ": cannot stat: " + why);
  }
  const std::string why = refusal(st, rules);
  if (!why.empty()) {
    ::close(fd);
    return make_error(
        st.st_size > rules.max_bytes && S_ISREG(st.st_mode) ? Status::kCapacityExceeded : Status::kInvalidArgument,
        name + ": refused: " + why);
  }
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, &bytes[got], bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (got != bytes.size())
    return make_error(Status::kInvalidArgument, name + ": read " + std::to_string(got) + " of " +
                                                    std::to_string(bytes.size()) + " bytes (changed while read?)");
  return bytes;
}

}  // namespace cdpr::host
