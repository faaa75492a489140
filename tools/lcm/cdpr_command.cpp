// cdpr-command: one command to a running simulation or winch-controller over LCM, and its answer.
//   cdpr-command [--key FILE --controller PUB] [--prefix CDPR_|CDPR_SIM_] [--wait S] [--lcm-url URL] SUBCOMMAND
//   SUBCOMMAND: move x y z e1 e2 e3 [--law is|std|std-long] [--shaper KIND] [--T s] [--alpha a]
//               | enable | stop | quick-stop | reset | shutdown
// Every option may come before or after the subcommand.
//
// With --key (an operator's key, `cdpr keygen --out FILE --name NAME`) the command is authenticated,
// for the one controller --controller names (its public identity, FILE.pub of `cdpr keygen
// --controller`, or ed25519:HEX): only a NONCE signed by that controller is taken (an unsigned one,
// a replayed one of another controller, a relayed one are ignored and counted), the command's MAC
// binds that controller, and only an answer signed by it and naming this command (sender, counter)
// is its answer. A "stale nonce" refusal carries the controller's current nonce: the command is
// sent again once with it (a replayed nonce heard first costs one round trip, never the command;
// a stop does not wait for the next NONCE at all: it goes at once and learns the nonce so);
// a "replayed counter" refusal (this machine's clock behind the last command) is retried once above
// the counter it names. STOP, QUICK_STOP and SHUTDOWN go on the stop lane (prefix + STOP) and are
// repeated every --repeat seconds, each time as a new command, until answered or --wait runs out:
// a flood that drops some datagrams does not drop the stop. Without --key the command is sent
// unsigned (a program run with --insecure-commands, cdpr-sim by default, takes it) and its answer is
// checked against --controller when given, else printed as unverified.
//
// Exit status (one table for every program): 0 the answer says the command was carried out (or a
// stop found nothing moving), or --wait 0 (sent, not confirmed); 1 refused (the answer says why);
// 2 bad options, key or identity; 3 transient: no LCM, no nonce from that controller, no answer
// within --wait (is it running, on this URL and prefix? a retry may get through).
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <sodium.h>

#include "cdpr/host/app/command_line.hpp"
#include "cdpr/command_t.hpp"
#include "cdpr/event_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/auth/identity.hpp"
#include "cdpr/host/lcm/command_answer.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"
#include "cdpr/nonce_t.hpp"
#include "cdpr/plan_t.hpp"

namespace {

namespace auth = cdpr::host::auth;
using Clock = std::chrono::steady_clock;

// The exit status table (docs/simulation-and-lcm.md; host/include/cdpr/host/exit_code.hpp's meanings).
using cdpr::host::ExitCode;  // the one table (host/exit_code.hpp)
constexpr int kExitDone = cdpr::host::exit_status(ExitCode::kDone),
              kExitRefused = cdpr::host::exit_status(ExitCode::kRefused),
              kExitUsage = cdpr::host::exit_status(ExitCode::kBadConfiguration),
              kExitTransient = cdpr::host::exit_status(ExitCode::kTransient);

struct Options {
  std::string url = "udpm://239.255.76.67:7667?ttl=0", prefix = "CDPR_SIM_", key_file, controller, law, shaper;
  double T = 0.0, alpha = 0.0, wait = 3.0, nonce_wait = 3.0, repeat = 0.1;
  std::vector<double> goal;
};

// What was heard, and this command's answer.
struct Session {
  std::string prefix;
  bool pinned = false;
  auth::PublicKey controller{};
  std::int64_t sender = 0;
  std::set<std::int64_t> counters;  // every counter this invocation sent
  // The nonce to sign with (from a verified NONCE, or from a verified refusal).
  bool have_nonce = false;
  std::int64_t nonce = 0;
  int unsigned_nonces = 0, foreign_nonces = 0, unsigned_answers = 0, foreign_answers = 0, stale_answers = 0;
  std::string foreign_identity;  // the first identity a foreign NONCE named
  bool answered = false;
  cdpr::event_t answer;
  std::string plan_text;

  // A signed message's check against --controller (unverified when none was given).
  auth::SignatureCheck check(const lcm::ReceiveBuffer* rbuf, const std::string& channel, auth::SignedTrailer* t) {
    if (!pinned) return auth::SignatureCheck::kOk;
    return auth::verify_signed(controller, channel, static_cast<const std::uint8_t*>(rbuf->data),
                               static_cast<int>(rbuf->data_size), t);
  }
  void on_nonce(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    cdpr::nonce_t n;
    if (n.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) return;
    const auth::SignatureCheck c = check(rbuf, channel, nullptr);
    if (c == auth::SignatureCheck::kUnsigned) ++unsigned_nonces;
    if (c == auth::SignatureCheck::kForeign || c == auth::SignatureCheck::kMalformed) {
      if (foreign_nonces++ == 0) foreign_identity = "ed25519:" + auth::hex(n.identity, sizeof n.identity);
    }
    if (c != auth::SignatureCheck::kOk) return;
    nonce = n.current;
    have_nonce = true;
  }
  void on_event(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    cdpr::event_t e;
    if (answered || e.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0 || e.command == 0) return;
    if (e.sender != sender) return;  // another operator's answer (or an event that answers none)
    auth::SignedTrailer t;
    const auth::SignatureCheck c = check(rbuf, channel, &t);
    const bool ours = counters.count(e.counter) > 0;
    if (c == auth::SignatureCheck::kUnsigned) unsigned_answers += ours;
    if (c != auth::SignatureCheck::kOk && c != auth::SignatureCheck::kUnsigned) foreign_answers += ours;
    if (c != auth::SignatureCheck::kOk) return;
    if (!ours) {
      ++stale_answers;  // signed, but to an earlier command (a replayed capture)
      return;
    }
    if (pinned) {
      nonce = t.nonce;  // the controller's current nonce, as this genuine answer says
      have_nonce = nonce != 0;
    }
    answer = e;
    answered = true;
  }
  void on_plan(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    cdpr::plan_t p;
    if (p.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) return;
    if (p.sender != sender || counters.count(p.counter) == 0 ||
        check(rbuf, channel, nullptr) != auth::SignatureCheck::kOk)
      return;
    char b[256];
    std::snprintf(b, sizeof b, "plan: %s, %.3f s, frequencies %.3f-%.3f Hz: %s\n", p.law.c_str(), p.duration, p.f_min,
                  p.f_max, p.status_text.c_str());
    plan_text += b;
  }
  // What was heard besides the answer, for a person ("" when nothing).
  std::string heard() const {
    std::string s;
    auto add = [&s](int n, const char* what) {
      if (n > 0) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + what;
    };
    add(unsigned_nonces, "unsigned nonces");
    add(foreign_nonces, ("nonces of another identity (" + foreign_identity + ")").c_str());
    add(unsigned_answers, "unsigned answers naming this command");
    add(foreign_answers, "answers naming this command not signed by the controller");
    add(stale_answers, "signed answers to earlier commands (replayed)");
    return s.empty() ? "" : "ignored: " + s;
  }
};

void declare(CLI::App& app, Options& o) {
  using cdpr::host::finite_range;
  namespace b = cdpr::host::bounds;
  app.fallthrough();
  app.add_option("--lcm-url", o.url, "LCM URL")->capture_default_str();
  app.add_option("--prefix", o.prefix, "channel prefix (CDPR_SIM_ for the simulation, CDPR_ for winch-controller)")
      ->check(CLI::IsMember({"CDPR_SIM_", "CDPR_"}))
      ->capture_default_str();
  app.add_option("--key", o.key_file, "your operator key (cdpr keygen --out FILE --name NAME): sign the command");
  app.add_option("--controller", o.controller,
                 "the controller's public identity (its FILE.pub from cdpr keygen --controller, or ed25519:HEX): only "
                 "its nonce and its signed answers are taken");
  app.add_option("--wait", o.wait, "seconds to wait for the answer (0: send and do not wait)")
      ->check(finite_range(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--nonce-wait", o.nonce_wait, "seconds to wait for the controller's nonce (with --key)")
      ->check(finite_range(0.0, 60.0))
      ->capture_default_str();
  app.add_option("--repeat", o.repeat, "stop, quick-stop, shutdown: sent again every S seconds until answered")
      ->check(finite_range(0.01, 10.0))
      ->capture_default_str();
  app.add_option("--law", o.law, "move: is (default), std, std-long")->check(CLI::IsMember({"is", "std", "std-long"}));
  app.add_option("--shaper", o.shaper, "move: shaper kind (the program's default when absent)");
  app.add_option("--T", o.T, "move: trapezoid duration (s; the program's default when absent)")
      ->check(finite_range(b::kMinT, b::kMaxT));
  app.add_option("--alpha", o.alpha, "move: acceleration fraction")->check(finite_range(b::kMinAlpha, b::kMaxAlpha));
  app.require_subcommand(1);
  CLI::App* move = app.add_subcommand("move", "a goal: plan, check and run a move to it");
  move->add_option("goal", o.goal, "x y z e1 e2 e3 (its controlled coordinates are the goal)")
      ->expected(6)
      ->required()
      ->check(finite_range(-b::kMaxCoordinate, b::kMaxCoordinate));
  app.add_subcommand("enable",
                     "bring the drives up and enable them (winch-controller waits for this after every start, "
                     "unless --enable-on-start)");
  app.add_subcommand("stop", "stop the move along its path (shaped)");
  app.add_subcommand("quick-stop", "the drives' quick stop (latched as a fault)");
  app.add_subcommand("reset", "reset a fault: re-enable the drives where they stand");
  app.add_subcommand("shutdown", "disable the drives and end the program");
}

std::int64_t wall_clock_ns() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::int8_t command_of(const std::string& name) {
  return name == "move"         ? cdpr::command_t::MOVE
         : name == "stop"       ? cdpr::command_t::STOP
         : name == "quick-stop" ? cdpr::command_t::QUICK_STOP
         : name == "reset"      ? cdpr::command_t::RESET
         : name == "enable"     ? cdpr::command_t::ENABLE
                                : cdpr::command_t::SHUTDOWN;
}

bool stop_like(std::int8_t c) {
  return c == cdpr::command_t::STOP || c == cdpr::command_t::QUICK_STOP || c == cdpr::command_t::SHUTDOWN;
}

// Sends the command once more, as a new command (a new counter): its bytes, or empty when it
// cannot be signed.
struct Sender {
  lcm::LCM* lcm = nullptr;
  const Options* o = nullptr;
  Session* s = nullptr;
  bool authenticated = false;
  auth::Key key;
  cdpr::command_t c{};
  std::string channel;
  std::int64_t next_counter = 0;
  std::int64_t sent_with = 0;  // the nonce the last one carried
  bool send() {
    std::int64_t counter = wall_clock_ns();
    if (counter <= next_counter) counter = next_counter;
    next_counter = counter + 1;
    std::vector<std::uint8_t> bytes;
    if (authenticated) {
      sent_with = s->have_nonce ? s->nonce : 0;
      bytes = auth::sign(key, s->controller, channel, counter, sent_with, c);
    } else {
      c.sender = 0;
      c.counter = counter;
      bytes.resize(static_cast<size_t>(c.getEncodedSize()));
      c.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    }
    if (bytes.empty()) return false;
    s->counters.insert(counter);
    return lcm->publish(channel, bytes.data(), static_cast<unsigned>(bytes.size())) == 0;
  }
};

// Waits for this command's answer, sending again as the command and the answers ask; the exit status.
// A stale-nonce or old-counter refusal is not the answer yet: it carries the controller's current
// nonce (or names the last counter), and the command goes again with it: once for a move, a reset,
// an enable; for a stop, a quick stop, a shutdown whenever it comes (they also go again every
// --repeat until a real answer).
int await_answer(lcm::LCM& lcm, const Options& o, Session& s, Sender& out) {
  const bool repeats = stop_like(out.c.command);
  const auto until = Clock::now() + std::chrono::duration<double>(o.wait);
  auto next_send = Clock::now() + std::chrono::duration<double>(o.repeat);
  int retries = 1;
  while (Clock::now() < until) {
    lcm.handleTimeout(10);
    if (s.answered) {
      const std::int8_t check = s.answer.check;
      const bool stale = check == static_cast<std::int8_t>(auth::Check::kStaleNonce);
      const bool old = check == static_cast<std::int8_t>(auth::Check::kReplayedCounter);
      if (out.authenticated && (stale || old) && (repeats || retries-- > 0)) {
        if (old) out.next_counter = s.answer.counter_floor + 1;
        if (old || out.sent_with != 0)  // (a first stop sent with nonce 0 only asked for it)
          std::printf("(%s: sent again with the controller's %s)\n", s.answer.text.c_str(),
                      stale ? "current nonce" : "counter");
        s.answered = false;
        if (!out.send()) return kExitTransient;
        next_send = Clock::now() + std::chrono::duration<double>(o.repeat);
        continue;
      }
      break;
    }
    if (repeats && Clock::now() >= next_send) {
      next_send += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.repeat));
      out.send();
    }
  }
  std::printf("%s", s.plan_text.c_str());
  const std::string heard = s.heard();
  if (!s.answered) {
    std::printf("no answer within %.1f s%s%s%s\n", o.wait,
                out.authenticated && !s.have_nonce ? " (no nonce heard from the controller)" : "",
                heard.empty() ? "" : "; ", heard.c_str());
    return kExitTransient;
  }
  const cdpr::host::Outcome outcome = cdpr::host::outcome(s.answer);
  std::printf("%s%s%s\n", s.answer.text.c_str(),
              outcome == cdpr::host::Outcome::kNothingToDo ? " (nothing was moving: the robot stays stopped)" : "",
              s.pinned ? "" : " [unverified: no --controller]");
  if (!heard.empty()) std::printf("(%s)\n", heard.c_str());
  return outcome == cdpr::host::Outcome::kRefused ? kExitRefused : kExitDone;
}

// Waits for a NONCE signed by the controller: false (and why, printed) when none came.
bool await_nonce(lcm::LCM& lcm, const Options& o, Session& s) {
  const auto until = Clock::now() + std::chrono::duration<double>(o.nonce_wait);
  while (!s.have_nonce && Clock::now() < until) lcm.handleTimeout(50);
  if (s.have_nonce) return true;
  const std::string heard = s.heard();
  std::fprintf(stderr, "error: no nonce signed by the controller %s on %sNONCE within %.1f s%s%s\n",
               ("ed25519:" + auth::fingerprint(s.controller) + "...").c_str(), o.prefix.c_str(), o.nonce_wait,
               heard.empty() ? " (is it running, with --command-key, on " : "; ",
               heard.empty() ? (o.url + "?)").c_str() : heard.c_str());
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cdpr-command: a command to cdpr-sim or winch-controller over LCM"};
  Options o;
  declare(app, o);
  if (const int rc = cdpr::host::parse_command_line(app, argc, argv); rc >= 0) return rc;
  const std::string name = app.get_subcommands().front()->get_name();
  if (name != "move" && (!o.law.empty() || !o.shaper.empty() || app.count("--T") || app.count("--alpha"))) {
    std::fprintf(stderr, "error: --law, --shaper, --T and --alpha belong to move, not %s\n", name.c_str());
    return kExitUsage;
  }
  Session s;
  s.prefix = o.prefix;
  Sender out;
  out.authenticated = !o.key_file.empty();
  if (out.authenticated && o.controller.empty()) {
    std::fprintf(stderr,
                 "error: --key needs --controller (the controller's FILE.pub or ed25519:HEX): a signed command is "
                 "bound to one controller, and only its nonce and answers are taken\n");
    return kExitUsage;
  }
  if (!o.controller.empty()) {
    auto pk = auth::load_public_identity(o.controller);
    if (!pk.ok()) {
      std::fprintf(stderr, "error: --controller: %s\n", pk.error().message.c_str());
      return kExitUsage;
    }
    s.controller = *pk;
    s.pinned = true;
  }
  if (out.authenticated) {
    auto loaded = auth::load_key(o.key_file);
    if (!loaded.ok()) {
      std::fprintf(stderr, "error: --key: %s\n", loaded.error().message.c_str());
      return kExitUsage;
    }
    out.key = *loaded;
    s.sender = out.key.id;
  }
  lcm::LCM lcm(o.url);
  if (!lcm.good()) {
    std::fprintf(stderr, "error: LCM: cannot open %s\n", o.url.c_str());
    return kExitTransient;
  }
  lcm.subscribe(o.prefix + "EVENTS", &Session::on_event, &s);
  lcm.subscribe(o.prefix + "PLAN", &Session::on_plan, &s);
  lcm.subscribe(o.prefix + "NONCE", &Session::on_nonce, &s);
  cdpr::command_t& c = out.c;
  c.command = command_of(name);
  for (size_t k = 0; k < o.goal.size() && k < 6; ++k) c.goal[k] = o.goal[k];
  c.law = o.law;
  c.shaper = o.shaper;
  c.T = o.T;
  c.alpha = o.alpha;
  c.utime = wall_clock_ns() / 1000;
  out.lcm = &lcm;
  out.o = &o;
  out.s = &s;
  // The stop lane for what stops; COMMAND for the rest.
  out.channel = o.prefix + (stop_like(c.command) ? "STOP" : "COMMAND");
  if (!out.authenticated) randombytes_buf(&out.next_counter, sizeof out.next_counter);  // binds the answer
  if (out.next_counter < 0) out.next_counter = -(out.next_counter + 1);
  // A stop goes at once: with the nonce heard, else with none, and the controller's signed refusal
  // gives the current one (a round trip of milliseconds, not the wait for the next NONCE). The
  // rest waits for a NONCE signed by the controller.
  if (out.authenticated && !stop_like(c.command) && !await_nonce(lcm, o, s)) return kExitTransient;
  if (!out.send()) {
    std::fprintf(stderr, "error: could not sign or publish on %s (--law, --shaper too long?)\n", out.channel.c_str());
    return kExitTransient;
  }
  if (o.wait <= 0.0) {
    std::printf("sent on %s (not confirmed: --wait 0)\n", out.channel.c_str());
    return kExitDone;
  }
  return await_answer(lcm, o, s, out);
}
