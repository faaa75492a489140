#include "cdpr/host/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace cdpr::host {
namespace {

Error io_error(const std::string& path, const char* doing, int err) {
  return make_error(Status::kIoError, path + ": " + doing + ": " + std::strerror(err));
}

// Every byte or the errno of the failure (a short write of a full disk is ENOSPC on the next call).
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return ENOSPC;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

std::string directory_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// A device, FIFO or terminal: written in place (there is nothing to rename over).
Error write_in_place(const std::string& path, std::string_view content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return io_error(path, "cannot open", errno);
  int err = write_all(fd, content.data(), content.size());
  if (err == 0 && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) err = errno;  // EINVAL: no fsync (a pipe)
  if (::close(fd) != 0 && err == 0) err = errno;
  return err ? io_error(path, "cannot write", err) : Error::ok();
}

}  // namespace

std::string temporary_sibling(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  return dir + "." + base + ".tmp-" + std::to_string(::getpid());
}

Error commit_file(const std::string& temporary, const std::string& path) {
  const int fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    ::unlink(temporary.c_str());
    return io_error(path, "cannot open its temporary file", err);
  }
  int err = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  if (err == 0 && ::rename(temporary.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(temporary.c_str());
    return io_error(path, "cannot write", err);
  }
  // The rename itself is durable once the directory is: a crash now leaves the new file.
  const int dir = ::open(directory_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    err = ::fsync(dir) == 0 ? 0 : errno;
    ::close(dir);
    if (err != 0 && err != EINVAL) return io_error(directory_of(path), "cannot sync the directory", err);
  }
  return Error::ok();
}

Error write_file_atomic(const std::string& path, std::string_view content) {
  if (path.empty()) return make_error(Status::kInvalidArgument, "an output file name is empty");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) return make_error(Status::kIoError, path + ": is a directory");
    return write_in_place(path, content);
  }
  // mkstemp: a fresh name nobody else writes (0600; the mode of an existing file is kept below).
  std::string tmp = directory_of(path) + "/." + path.substr(path.find_last_of('/') + 1) + ".XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) return io_error(path, "cannot create a temporary file beside it", errno);
  const mode_t mode = ::stat(path.c_str(), &st) == 0 ? (st.st_mode & 07777) : (0666 & ~[] {
    const mode_t m = ::umask(0);
    ::umask(m);
    return m;
  }());
  int err = write_all(fd, content.data(), content.size());
  if (err == 0 && ::fchmod(fd, mode) != 0) err = errno;
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    return io_error(path, "cannot write", err);
  }
  return commit_file(tmp, path);
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0)
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  char* ra = ::realpath(directory_of(a).c_str(), nullptr);
  char* rb = ::realpath(directory_of(b).c_str(), nullptr);
  const bool same =
      ra && rb && std::strcmp(ra, rb) == 0 && a.substr(a.find_last_of('/') + 1) == b.substr(b.find_last_of('/') + 1);
  std::free(ra);
  std::free(rb);
  return same;
}

Error refuse_output_onto_input(const NamedPath& output, const std::vector<NamedPath>& inputs, bool force) {
  if (force || output.path.empty()) return Error::ok();
  for (const NamedPath& in : inputs)
    if (!in.path.empty() && same_file(output.path, in.path))
      return make_error(Status::kInvalidArgument, output.option + " " + output.path + " is also " + in.option +
                                                      ": give --force to replace the input");
  return Error::ok();
}

Error flush_stdout() {
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout))
    return make_error(Status::kIoError, std::string("stdout: cannot write: ") + std::strerror(errno ? errno : EIO));
  return Error::ok();
}

Result<std::string> read_file_capped(const std::string& path, std::uint64_t max_bytes, const std::string& what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return io_error(path, "cannot open", errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return io_error(path, "cannot read", err);
  }
  if (S_ISREG(st.st_mode) && static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    ::close(fd);
    return make_error(Status::kCapacityExceeded, path + ": " + std::to_string(st.st_size) + " bytes: " + what +
                                                     " larger than " + std::to_string(max_bytes) +
                                                     " bytes are refused");
  }
  std::string text;
  char chunk[65536];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      return io_error(path, "cannot read", err);
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) {  // a pipe or a growing file
      ::close(fd);
      return make_error(Status::kCapacityExceeded,
                        path + ": " + what + " larger than " + std::to_string(max_bytes) + " bytes are refused");
    }
    text.append(chunk, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

// ---- streamed files ---------------------------------------------------------------------------------

StreamFile::~StreamFile() {
  (void)close();
}

Error StreamFile::open(const std::string& path, bool replace, const std::string& what) {
  path_ = path;
  what_ = what;
  error_ = Error::ok();
  struct stat st {};
  const bool special = ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);  // /dev/full, a FIFO
  int flags = O_WRONLY | O_CREAT | O_CLOEXEC | O_NOCTTY;
  if (!special) flags |= replace ? O_TRUNC : O_EXCL;
  fd_ = ::open(path.c_str(), flags, 0644);
  if (fd_ < 0) {
    if (errno == EEXIST)
      error_ = make_error(Status::kIoError,
                          what + " " + path + " exists (the previous run's?): move it away or give --overwrite");
    else
      error_ = io_error(path, ("cannot create " + what).c_str(), errno);
    return error_;
  }
  buffer_.reserve(1 << 16);
  last_write_ns_ = now_ns();
  return Error::ok();
}

Error StreamFile::write_buffer() {
  if (buffer_.empty() || fd_ < 0 || error_) return error_;
  if (const int err = write_all(fd_, buffer_.data(), buffer_.size())) error_ = io_error(path_, "cannot write", err);
  buffer_.clear();
  last_write_ns_ = now_ns();
  return error_;
}

Error StreamFile::append(std::string_view record) {
  if (error_ || fd_ < 0) return error_;
  // A record never straddles two write() calls: the buffer goes out before one that would not fit.
  if (buffer_.size() + record.size() > buffer_.capacity() && write_buffer()) return error_;
  buffer_.append(record.data(), record.size());
  if (buffer_.size() >= buffer_.capacity() || now_ns() - last_write_ns_ >= 1'000'000'000) (void)write_buffer();
  return error_;
}

Error StreamFile::flush() {
  return write_buffer();
}

Error StreamFile::flush_if_due() {
  if (buffer_.empty() || now_ns() - last_write_ns_ < 1'000'000'000) return error_;
  return write_buffer();
}

Error StreamFile::close() {
  if (fd_ < 0) return error_;
  (void)write_buffer();
  if (!error_ && ::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) error_ = io_error(path_, "cannot sync", errno);
  if (::close(fd_) != 0 && !error_) error_ = io_error(path_, "cannot close", errno);
  fd_ = -1;
  return error_;
}

}  // namespace cdpr::host
