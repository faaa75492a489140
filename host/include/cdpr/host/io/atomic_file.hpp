// Files that are whole or absent (issue 20): the one way host/, tools/ and targets/ write a file.
//
// A whole file (robot file, JSON, CSV, PNG, DCF) is written to a temporary name in the same directory,
// flushed, fsync'ed, renamed over the target and the directory fsync'ed: a crash or a full disk leaves
// the old file or the new one, never a torn one. A target that exists and is not a regular file (a
// device such as /dev/full, a FIFO, /dev/stdout) is written in place, and its write errors reported.
// Every error names the file and the cause (ENOSPC, EIO, ...).
//
// A streamed file (a program's --csv and --log) is created new (an existing file is refused unless
// the caller allows replacing it), written in whole records with write(2) only (a SIGKILL leaves
// whole records: the kernel has every byte that write() returned), and flushed at least once a second.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cdpr/host/error.hpp"

namespace cdpr::host {

// Replaces `path` by `content` as described above. kIoError "PATH: cannot write: No space left on device".
Error write_file_atomic(const std::string& path, std::string_view content);

// The temporary name write_file_atomic() would use for `path` is up to the caller when a tool writes
// the file itself (gnuplot's PNG): it writes to temporary_sibling(path), then commit_file() renames it.
std::string temporary_sibling(const std::string& path);
// fsyncs `temporary`, renames it to `path`, fsyncs the directory; removes `temporary` on failure.
Error commit_file(const std::string& temporary, const std::string& path);

// Whether two paths name one file (same device and inode; the same normalised path when `b` does not exist).
bool same_file(const std::string& a, const std::string& b);
// `--out` onto one of the inputs: refused ("--out FILE is also --robot: give --force to replace it")
// unless `force`. `inputs`: {option, path} pairs.
struct NamedPath {
  std::string option;
  std::string path;
};
Error refuse_output_onto_input(const NamedPath& output, const std::vector<NamedPath>& inputs, bool force);

// Flushes stdout and reports what a full disk or a closed pipe did to it ("stdout: cannot write: ...").
Error flush_stdout();

// A file over `max_bytes` (checked with stat() before reading) is refused naming the limit.
Result<std::string> read_file_capped(const std::string& path, std::uint64_t max_bytes, const std::string& what);

// A streamed output. Not thread-safe: one writer thread.
class StreamFile {
 public:
  StreamFile() = default;
  ~StreamFile();
  StreamFile(const StreamFile&) = delete;
  StreamFile& operator=(const StreamFile&) = delete;

  // Creates `path` (O_EXCL: an existing file is refused, "PATH exists (the previous run's?): give
  // --overwrite to replace it", unless `replace`). `what` names it in errors ("the CSV", "the LCM log").
  Error open(const std::string& path, bool replace, const std::string& what);
  bool is_open() const { return fd_ >= 0; }
  // One whole record (a CSV line with its newline, an LCM event). Buffered; written when the buffer
  // is full or a second has passed since the last write. After the first error every call returns it.
  Error append(std::string_view record);
  // Writes what is buffered (whole records).
  Error flush();
  // flush() when a second has passed since the last write (called by the writer's idle loop).
  Error flush_if_due();
  // Flush, fsync, close. The first error of the file's life, if any.
  Error close();
  const Error& error() const { return error_; }
  const std::string& path() const { return path_; }

 private:
  Error write_buffer();
  int fd_ = -1;
  std::string path_, what_;
  std::string buffer_;
  std::int64_t last_write_ns_ = 0;
  Error error_;
};

}  // namespace cdpr::host
