// Locking a real-time program's memory (winch-controller's control thread: no page fault in the cycle).
#pragma once

#include <cstddef>

#include <sys/mman.h>

namespace cdpr::host {

// mlockall for a real-time program that also listens to LCM: locks what is mapped now (the cycle's
// memory, allocated before, and a prefaulted stack), not what is allocated later. MCL_FUTURE would
// fault in and lock every reassembly buffer LCM 1.3.1 mallocs for a first fragment on a subscribed
// channel, of the size the datagram claims (up to 256 MiB, ~0.1 s of the LCM thread each): twenty
// such datagrams took 246 MB of locked memory and delayed a SHUTDOWN 2.2 s. Without MCL_FUTURE the
// claimed buffer is an untouched mapping: only the bytes that arrive become resident.
inline int lock_current_memory() {
  volatile unsigned char stack[512 * 1024];
  for (std::size_t i = 0; i < sizeof stack; i += 4096) stack[i] = 0;
  return mlockall(MCL_CURRENT);
}

}  // namespace cdpr::host
