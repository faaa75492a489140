// Reading a file a program is given (a key, an identity, a vendor's EDS, an experiments file): only
// what a careless site or an attacker on the machine cannot turn against the program.
//
// The file is opened O_NONBLOCK (a FIFO or a device given as the file returns at once instead of
// hanging the program, /dev/zero is not read for ever), fstat'ed before anything is read, and refused
// unless it is a regular file of at most `max_bytes` (the cap is applied before a byte is read), and,
// for a secret, owned by the effective user or by root (anyone else could rewrite it) and of a mode
// no more open than `max_mode` (0640: the service's group may read; nobody else). Every refusal
// names the file and the reason.
#pragma once

#include <string>

#include "cdpr/host/error.hpp"

namespace cdpr::host {

struct FileRules {
  long max_bytes = 4096;     // larger is refused before it is read
  unsigned max_mode = 0640;  // the permission bits allowed (07777: any)
  bool owner_checked = true;
  // A secret (the defaults) or a file anyone may hand the program, capped at `bytes`.
  static FileRules secret(long bytes) { return FileRules{bytes, 0640, true}; }
  static FileRules input(long bytes) { return FileRules{bytes, 07777, false}; }
};

// The file's bytes, or an Error naming the file (and `what` it is) and what is wrong with it.
Result<std::string> read_bounded_file(const std::string& path, const FileRules& rules, const char* what);

}  // namespace cdpr::host
