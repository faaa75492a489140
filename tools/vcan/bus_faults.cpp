// cdpr-bus-faults: a fault injector between a CANopen master and its drives on a real kernel. It
// forwards every frame between two SocketCAN interfaces (the master's side and the drives' side:
// vcan0 and vcan1) and, on commands read from stdin, drops, delays, duplicates or reorders the
// frames of a class for a while, jitters the SYNC, or puts an error frame on the master's side.
// Randomness (a drop probability, the jitter) comes from --seed: every run the same.
//
// Why a program and not the kernel's can-gw (Debian's 6.1 kernel has can-gw.ko): can-gw forwards,
// filters and rewrites frames, but has no probability, delay, duplication or reordering.
//
// Commands, one a line (CLASS: sync, nmt, targets, rpdo, tpdo, emcy, heartbeat, sdo, all, or a
// COB-ID 0x..; ":NODE" for one node's):
//   drop CLASS SECONDS [PROBABILITY]   delay CLASS SECONDS MICROSECONDS
//   duplicate CLASS SECONDS            reorder CLASS SECONDS   (each frame held until the next one)
//   jitter SECONDS MICROSECONDS        (each SYNC delayed by a uniform 0..MICROSECONDS)
//   error warning|passive|bus-off      clear   (every fault off)   quit
// Each command is echoed with its time; at the end (quit, EOF, SIGINT/SIGTERM) the counters.
// Exit status: 0; 2 bad options or an interface that cannot be opened.
#include <poll.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <ctime>
#include <deque>
#include <random>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "cdpr/bus/canopen.hpp"
#include "cdpr/host/app/command_line.hpp"
#include "cdpr/host/can/socketcan_port.hpp"
#include "cdpr/host/exit_code.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

std::uint64_t now_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000ull + static_cast<std::uint64_t>(ts.tv_nsec) / 1000;
}

// A frame class by its COB-ID (CiA 301's predefined connection set: the function code is id >> 7),
// optionally of one node ("tpdo:3"): sync, nmt, targets (RPDO1), rpdo (1-4), tpdo (1-4), emcy,
// heartbeat, sdo, all, or one COB-ID (0x183).
bool in_class(const std::string& spec, std::uint32_t id) {
  using namespace cdpr::bus;
  const size_t colon = spec.find(':');
  const std::string cls = spec.substr(0, colon);
  const std::uint32_t node = id & 0x7F, code = id >> 7;
  if (colon != std::string::npos && node != std::stoul(spec.substr(colon + 1))) return false;
  if (cls == "all") return true;
  if (cls == "sync") return id == kSyncId;
  if (cls == "nmt") return id == kNmtId;
  if (node == 0) return false;
  if (cls == "targets") return code == (kRpdo1Base >> 7);
  if (cls == "rpdo") return code == 4 || code == 6 || code == 8 || code == 10;
  if (cls == "tpdo") return code == 3 || code == 5 || code == 7 || code == 9;
  if (cls == "emcy") return code == (kEmcyBase >> 7);
  if (cls == "heartbeat") return code == (kHeartbeatBase >> 7);
  if (cls == "sdo") return code == (kSdoTxBase >> 7) || code == (kSdoRxBase >> 7);
  return cls.rfind("0x", 0) == 0 && std::stoul(cls, nullptr, 16) == id;
}

struct Fault {
  std::string kind, cls;
  std::uint64_t until_us = 0;
  double probability = 1.0;
  std::uint64_t delay_us = 0;
};

struct Counters {
  std::uint64_t forwarded = 0, dropped = 0, delayed = 0, duplicated = 0, reordered = 0, jittered = 0, errors = 0;
};

struct Held {
  std::uint64_t release_us;
  cdpr::bus::CanFrame frame;
  bool to_drives;
};

class Injector {
 public:
  Injector(cdpr::host::SocketCanPort& master, cdpr::host::SocketCanPort& drives, unsigned seed)
      : master_(master), drives_(drives), rng_(seed) {}

  // A command line: false (and said) when it is not one.
  bool command(const std::string& line, std::uint64_t now) {
    std::istringstream in(line);
    std::string verb;
    in >> verb;
    if (verb.empty()) return true;
    Fault f;
    f.kind = verb;
    double seconds = 0.0;
    if (verb == "quit") {
      g_stop = 1;
    } else if (verb == "clear") {
      faults_.clear();
    } else if (verb == "error") {
      std::string what;
      in >> what;
      return error_frame(what);
    } else if (verb == "jitter") {
      double us = 0.0;
      if (!(in >> seconds >> us) || seconds <= 0.0 || us < 0.0) return bad(line);
      f.cls = "sync";
      f.delay_us = static_cast<std::uint64_t>(us);
    } else if (verb == "drop" || verb == "delay" || verb == "duplicate" || verb == "reorder") {
      if (!(in >> f.cls >> seconds) || seconds <= 0.0) return bad(line);
      double x = 0.0;
      if (verb == "drop" && (in >> x)) f.probability = x;
      if (verb == "delay") {
        if (!(in >> x) || x <= 0.0) return bad(line);
        f.delay_us = static_cast<std::uint64_t>(x);
      }
    } else {
      return bad(line);
    }
    if (seconds > 0.0) {
      f.until_us = now + static_cast<std::uint64_t>(seconds * 1e6);
      faults_.push_back(f);
    }
    std::printf("bus-faults: %.6f s: %s\n", now * 1e-6, line.c_str());
    std::fflush(stdout);
    return true;
  }

  // One frame from one side: forwarded, held or dropped as the active faults say.
  void forward(const cdpr::bus::CanFrame& f, bool to_drives, std::uint64_t now) {
    std::uint64_t delay = 0;
    bool duplicate = false, reorder = false;
    for (const Fault& fault : faults_) {
      if (now > fault.until_us || !in_class(fault.cls, f.id())) continue;
      if (fault.kind == "drop" && (fault.probability >= 1.0 || uniform_(rng_) < fault.probability)) {
        ++counters_.dropped;
        return;
      }
      if (fault.kind == "delay") delay = std::max(delay, fault.delay_us);
      if (fault.kind == "jitter") {
        delay = std::max<std::uint64_t>(delay, static_cast<std::uint64_t>(uniform_(rng_) * fault.delay_us));
        ++counters_.jittered;
      }
      duplicate = duplicate || fault.kind == "duplicate";
      reorder = reorder || fault.kind == "reorder";
    }
    if (delay > 0) {
      ++counters_.delayed;
      held_.push_back({now + delay, f, to_drives});
      return;
    }
    if (reorder && !reordering_) {  // held back: it goes out after the next frame of this side
      ++counters_.reordered;
      reordering_ = true;
      swapped_ = {0, f, to_drives};
      return;
    }
    out(f, to_drives);
    if (duplicate) {
      ++counters_.duplicated;
      out(f, to_drives);
    }
    if (reordering_ && swapped_.to_drives == to_drives) {
      reordering_ = false;
      out(swapped_.frame, to_drives);
    }
  }

  // Releases the delayed frames that are due; the time of the next one (0: none).
  std::uint64_t release(std::uint64_t now) {
    std::uint64_t next = 0;
    for (auto it = held_.begin(); it != held_.end();) {
      if (it->release_us <= now) {
        out(it->frame, it->to_drives);
        it = held_.erase(it);
      } else {
        next = next == 0 ? it->release_us : std::min(next, it->release_us);
        ++it;
      }
    }
    return next;
  }

  void report() const {
    std::printf(
        "bus-faults: forwarded %llu, dropped %llu, delayed %llu (jittered %llu), duplicated %llu, reordered %llu, "
        "error frames %llu\n",
        static_cast<unsigned long long>(counters_.forwarded), static_cast<unsigned long long>(counters_.dropped),
        static_cast<unsigned long long>(counters_.delayed), static_cast<unsigned long long>(counters_.jittered),
        static_cast<unsigned long long>(counters_.duplicated), static_cast<unsigned long long>(counters_.reordered),
        static_cast<unsigned long long>(counters_.errors));
    std::fflush(stdout);
  }

 private:
  bool bad(const std::string& line) {
    std::printf("bus-faults: not a command: %s\n", line.c_str());
    std::fflush(stdout);
    return false;
  }
  // SocketCAN error frames (linux/can/error.h): a controller problem (class 0x04, data[1] 0x08 or
  // 0x20: error warning / error passive, receive side) or bus-off (class 0x40).
  bool error_frame(const std::string& what) {
    cdpr::bus::CanFrame f;
    f.len = 8;
    if (what == "bus-off") {
      f.can_id = cdpr::bus::kCanErrFlag | cdpr::bus::kCanErrBusOff;
    } else if (what == "warning" || what == "passive") {
      f.can_id = cdpr::bus::kCanErrFlag | 0x04u;
      f.data[1] = what == "warning" ? 0x04 : 0x10;  // CAN_ERR_CRTL_RX_WARNING / _RX_PASSIVE
    } else {
      return bad("error " + what);
    }
    ++counters_.errors;
    master_.send(f);
    std::printf("bus-faults: %.6f s: error %s\n", now_us() * 1e-6, what.c_str());
    std::fflush(stdout);
    return true;
  }
  void out(const cdpr::bus::CanFrame& f, bool to_drives) {
    (to_drives ? drives_ : master_).send(f);
    ++counters_.forwarded;
  }

  cdpr::host::SocketCanPort& master_;
  cdpr::host::SocketCanPort& drives_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::deque<Fault> faults_;
  std::deque<Held> held_;
  Held swapped_{};
  bool reordering_ = false;
  Counters counters_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cdpr-bus-faults: forwards frames between a master's and its drives' CAN interfaces, with faults"};
  std::string master_if = "vcan0", drives_if = "vcan1";
  unsigned seed = 1;
  app.add_option("--master", master_if, "the master's interface")->capture_default_str();
  app.add_option("--drives", drives_if, "the drives' interface")->capture_default_str();
  app.add_option("--seed", seed, "seed of the drops' and the jitter's random draws")->capture_default_str();
  if (const int rc = cdpr::host::parse_command_line(app, argc, argv); rc >= 0) return rc;
  auto master = cdpr::host::SocketCanPort::open(master_if);
  auto drives = cdpr::host::SocketCanPort::open(drives_if);
  for (const auto* port : {&master, &drives}) {
    if (!*port) {
      std::fprintf(stderr, "error: %s\n", port->error().message.c_str());
      return cdpr::host::exit_status(cdpr::host::ExitCode::kBadConfiguration);
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  Injector injector(**master, **drives, seed);
  std::printf("bus-faults: forwarding %s <-> %s (seed %u)\n", master_if.c_str(), drives_if.c_str(), seed);
  std::fflush(stdout);
  pollfd fds[3] = {{(*master)->descriptor(), POLLIN, 0}, {(*drives)->descriptor(), POLLIN, 0}, {0, POLLIN, 0}};
  std::string line_buffer;
  bool input_open = true;
  std::uint64_t next_release = 0;
  cdpr::bus::FrameBuffer rx;
  while (!g_stop) {
    const std::uint64_t t = now_us();
    int timeout_ms = 100;
    if (next_release != 0) timeout_ms = next_release <= t ? 0 : static_cast<int>((next_release - t + 999) / 1000);
    if (poll(fds, input_open ? 3 : 2, timeout_ms) < 0) continue;  // EINTR: the signal is looked at above
    const std::uint64_t now = now_us();
    for (int side = 0; side < 2; ++side) {
      rx.clear();
      (side == 0 ? **master : **drives).receive(rx);
      for (int k = 0; k < rx.count; ++k)
        if (!rx.frames[k].is_error()) injector.forward(rx.frames[k], side == 0, now);
    }
    if (input_open && (fds[2].revents & (POLLIN | POLLHUP))) {
      char chunk[512];
      const ssize_t n = read(0, chunk, sizeof chunk);
      if (n <= 0) {
        input_open = false;
      } else {
        line_buffer.append(chunk, static_cast<size_t>(n));
        for (size_t nl; (nl = line_buffer.find('\n')) != std::string::npos; line_buffer.erase(0, nl + 1))
          injector.command(line_buffer.substr(0, nl), now);
      }
    }
    next_release = injector.release(now_us());
  }
  injector.report();
  return 0;
}
