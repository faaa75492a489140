// cdpr-command: sends one command to a running simulation or winch-controller over LCM.
//   cdpr-command [--key FILE] [--prefix CDPR_|CDPR_SIM_] [--wait S] [--lcm-url URL] SUBCOMMAND
//   SUBCOMMAND: move x y z e1 e2 e3 [--law is|std|std-long] [--shaper KIND] [--T s] [--alpha a]
//               | enable | stop | quick-stop | reset | shutdown
// Every option may come before or after the subcommand. With --key (a file from `cdpr keygen`)
// the command is authenticated: it waits for the program's nonce (its NONCE channel, once a second)
// and signs the command with it, the channel name and a counter (host/auth); without --key it is
// sent as is, which only a program run with --insecure-commands (cdpr-sim by default) takes.
// The program plans a goal outside its cycle and answers on its EVENTS and PLAN channels (lcm-spy
// shows them; --wait prints the answer here: a refusal, or the controller's acknowledgement of the
// command sent, host/lcm/command_answer.hpp: a stop, a shutdown, ... each by its own event).
// Exit status: 0 sent (and, with --wait, answered); 1 no answer within --wait; 2 bad options or key;
// 3 no LCM or no nonce from the program (transient: is it running, on this URL and prefix?).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "cdpr/command_t.hpp"
#include "cdpr/event_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/lcm/command_answer.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"
#include "cdpr/nonce_t.hpp"
#include "cdpr/plan_t.hpp"

namespace {

struct Answer {
  std::int8_t command = 0;  // what was sent: its answer is what host::answers_command says
  bool heard = false;
  std::string text;
  bool have_nonce = false;
  std::int64_t nonce = 0;
  void on_event(const lcm::ReceiveBuffer*, const std::string&, const cdpr::event_t* e) {
    if (cdpr::host::answers_command(command, *e)) {
      text += e->text + "\n";
      heard = true;
    }
  }
  void on_plan(const lcm::ReceiveBuffer*, const std::string&, const cdpr::plan_t* p) {
    char b[256];
    std::snprintf(b, sizeof b, "plan: %s, %.3f s, frequencies %.3f-%.3f Hz: %s\n", p->law.c_str(), p->duration,
                  p->f_min, p->f_max, p->status_text.c_str());
    text += b;
  }
  void on_nonce(const lcm::ReceiveBuffer*, const std::string&, const cdpr::nonce_t* n) {
    nonce = n->nonce;
    have_nonce = true;
  }
};

struct Options {
  std::string url = "udpm://239.255.76.67:7667?ttl=0", prefix = "CDPR_SIM_", key_file, law, shaper;
  double T = 0.0, alpha = 0.0, wait = 0.0, nonce_wait = 3.0;
  std::vector<double> goal;
};

// Every option on the app, and the subcommands fall through to it: options before or after the
// subcommand mean the same. The move's own options are refused with another subcommand.
void declare(CLI::App& app, Options& o) {
  using cdpr::host::finite_range;
  namespace b = cdpr::host::bounds;
  app.fallthrough();
  app.add_option("--lcm-url", o.url, "LCM URL")->capture_default_str();
  app.add_option("--prefix", o.prefix, "channel prefix (CDPR_SIM_ for the simulation, CDPR_ for winch-controller)")
      ->check(CLI::IsMember({"CDPR_SIM_", "CDPR_"}))
      ->capture_default_str();
  app.add_option("--key", o.key_file, "command key (cdpr keygen --out FILE): sign the command");
  app.add_option("--wait", o.wait, "seconds to wait for the program's answer (EVENTS, PLAN) and print it")
      ->check(finite_range(0.0, 600.0));
  app.add_option("--nonce-wait", o.nonce_wait, "seconds to wait for the program's nonce (with --key)")
      ->check(finite_range(0.0, 60.0))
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cdpr-command: a command to cdpr-sim or winch-controller over LCM"};
  Options o;
  declare(app, o);
  CLI11_PARSE(app, argc, argv);
  const std::string name = app.get_subcommands().front()->get_name();
  if (name != "move" && (!o.law.empty() || !o.shaper.empty() || app.count("--T") || app.count("--alpha"))) {
    std::fprintf(stderr, "error: --law, --shaper, --T and --alpha belong to move, not %s\n", name.c_str());
    return 2;
  }
  cdpr::host::auth::Key key;
  const bool authenticated = !o.key_file.empty();
  if (authenticated) {
    auto loaded = cdpr::host::auth::load_key(o.key_file);
    if (!loaded.ok()) {
      std::fprintf(stderr, "error: --key: %s\n", loaded.error().message.c_str());
      return 2;
    }
    key = *loaded;
  }

  lcm::LCM lcm(o.url);
  if (!lcm.good()) {
    std::fprintf(stderr, "error: LCM: cannot open %s\n", o.url.c_str());
    return 3;
  }
  Answer answer;
  lcm.subscribe(o.prefix + "EVENTS", &Answer::on_event, &answer);
  lcm.subscribe(o.prefix + "PLAN", &Answer::on_plan, &answer);
  lcm.subscribe(o.prefix + "NONCE", &Answer::on_nonce, &answer);
  cdpr::command_t c{};
  c.command = name == "move"         ? cdpr::command_t::MOVE
              : name == "stop"       ? cdpr::command_t::STOP
              : name == "quick-stop" ? cdpr::command_t::QUICK_STOP
              : name == "reset"      ? cdpr::command_t::RESET
              : name == "enable"     ? cdpr::command_t::ENABLE
                                     : cdpr::command_t::SHUTDOWN;
  answer.command = c.command;
  for (size_t k = 0; k < o.goal.size() && k < 6; ++k) c.goal[k] = o.goal[k];
  c.law = o.law;
  c.shaper = o.shaper;
  c.T = o.T;
  c.alpha = o.alpha;
  c.utime = wall_clock_ns() / 1000;
  const std::string channel = o.prefix + "COMMAND";
  std::vector<std::uint8_t> bytes;
  if (authenticated) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.nonce_wait);
    while (!answer.have_nonce && std::chrono::steady_clock::now() < until) lcm.handleTimeout(50);
    if (!answer.have_nonce) {
      std::fprintf(stderr,
                   "error: no nonce on %sNONCE within %.1f s (is the program running with --command-key, on %s?)\n",
                   o.prefix.c_str(), o.nonce_wait, o.url.c_str());
      return 3;
    }
    // The counter: the wall clock in ns, increasing from one invocation to the next with no state
    // file; it only has to increase within one nonce's two seconds (a clock set back is refused
    // at most that long).
    bytes = cdpr::host::auth::sign(key, channel, wall_clock_ns(), answer.nonce, c);
    if (bytes.empty()) {
      std::fprintf(stderr, "error: the command is too long to be one (--law, --shaper)\n");
      return 2;
    }
  } else {
    bytes.resize(static_cast<size_t>(c.getEncodedSize()));
    c.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  }
  if (lcm.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size())) != 0) {
    std::fprintf(stderr, "error: could not publish on %s\n", channel.c_str());
    return 3;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait);
  while (o.wait > 0.0 && std::chrono::steady_clock::now() < until && !answer.heard) lcm.handleTimeout(50);
  if (o.wait > 0.0) {
    std::printf("%s", answer.text.empty() ? "no answer\n" : answer.text.c_str());
    return answer.heard ? 0 : 1;
  }
  return 0;
}
