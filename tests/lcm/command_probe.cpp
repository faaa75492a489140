// command_probe: the test's operator and attacker in one program (tests/lcm/command_security_test.sh).
// Sends one command over LCM (signed with --key, or not; any T, unlike cdpr-command, which bounds
// it), optionally inside a bounded flood of signed RESETs at a given rate, and measures the time
// from sending it to hearing the program's EVENTS message named --expect.
// Prints "latency_ms X" (exit 0), or "no event" (exit 1). With --capture FILE it also writes the
// command's bytes (a recording for a replay).
#include <chrono>
#include <cstring>
#include <cstdio>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "cdpr/host/app/command_line.hpp"
#include "cdpr/command_t.hpp"
#include "cdpr/event_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/nonce_t.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Heard {
  std::string expect;
  bool got = false, have_nonce = false;
  Clock::time_point at;
  std::int64_t nonce = 0;
  cdpr::host::auth::PublicKey controller{};
  void on_event(const lcm::ReceiveBuffer*, const std::string&, const cdpr::event_t* e) {
    if (!got && !expect.empty() && (e->name == expect || e->text.find(expect) != std::string::npos)) {
      got = true;
      at = Clock::now();
    }
  }
  void on_nonce(const lcm::ReceiveBuffer*, const std::string&, const cdpr::nonce_t* n) {
    nonce = n->current;  // (a probe: it trusts the first nonce and takes the identity it names)
    std::memcpy(controller.data(), n->identity, controller.size());
    have_nonce = true;
  }
};

std::int8_t code(const std::string& name) {
  if (name == "move") return cdpr::command_t::MOVE;
  if (name == "stop") return cdpr::command_t::STOP;
  if (name == "quick-stop") return cdpr::command_t::QUICK_STOP;
  if (name == "reset") return cdpr::command_t::RESET;
  return cdpr::command_t::SHUTDOWN;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"command_probe: one command (in a flood), and how long until the program reports it"};
  std::string url = "udpm://239.255.76.67:7667?ttl=0", prefix = "CDPR_", key_file, send = "quick-stop", expect, capture;
  std::vector<double> goal = {1.82, 0.55, -0.37, 0.38, -0.25, 0};
  double T = 0, timeout = 3, rate = 10000;
  int flood = 0;
  app.add_option("--lcm-url", url);
  app.add_option("--prefix", prefix);
  app.add_option("--key", key_file);
  app.add_option("--send", send)->check(CLI::IsMember({"move", "stop", "quick-stop", "reset", "shutdown"}));
  app.add_option("--goal", goal)->expected(6);
  app.add_option("--T", T);
  app.add_option("--expect", expect, "the EVENTS name (or words of its text) that answers");
  app.add_option("--timeout", timeout)->check(CLI::Range(0.1, 30.0));
  app.add_option("--flood", flood, "signed RESETs around the command (half before, half after)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--rate", rate, "the flood's rate (Hz)")->check(CLI::Range(1.0, 100000.0));
  app.add_option("--capture", capture, "write the command's bytes here");
  if (const int rc = cdpr::host::parse_command_line(app, argc, argv); rc >= 0) return rc;
  lcm::LCM lcm(url);
  if (!lcm.good()) return 3;
  Heard heard;
  heard.expect = expect;
  lcm.subscribe(prefix + "EVENTS", &Heard::on_event, &heard);
  lcm.subscribe(prefix + "NONCE", &Heard::on_nonce, &heard);
  cdpr::host::auth::Key key;
  if (!key_file.empty()) {
    auto k = cdpr::host::auth::load_key(key_file);
    if (!k.ok()) {
      std::fprintf(stderr, "error: %s\n", k.error().message.c_str());
      return 2;
    }
    key = *k;
    const auto until = Clock::now() + std::chrono::seconds(3);
    while (!heard.have_nonce && Clock::now() < until) lcm.handleTimeout(50);
    if (!heard.have_nonce) {
      std::printf("no nonce\n");
      return 3;
    }
  }
  const std::string channel = prefix + "COMMAND";
  std::int64_t counter =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  auto bytes_of = [&](std::int8_t what) {
    cdpr::command_t c{};
    c.command = what;
    for (int k = 0; k < 6; ++k) c.goal[k] = goal[static_cast<size_t>(k)];
    c.T = what == cdpr::command_t::MOVE ? T : 0.0;
    if (!key_file.empty()) return cdpr::host::auth::sign(key, heard.controller, channel, ++counter, heard.nonce, c);
    std::vector<std::uint8_t> b(static_cast<size_t>(c.getEncodedSize()));
    c.encode(b.data(), 0, static_cast<int>(b.size()));
    return b;
  };
  const auto period = std::chrono::duration<double>(1.0 / rate);
  auto next = Clock::now();
  auto flood_some = [&](int n) {
    for (int k = 0; k < n; ++k) {
      const auto b = bytes_of(cdpr::command_t::RESET);
      lcm.publish(channel, b.data(), static_cast<unsigned>(b.size()));
      next += std::chrono::duration_cast<Clock::duration>(period);
      std::this_thread::sleep_until(next);
      lcm.handleTimeout(0);
    }
  };
  flood_some(flood / 2);
  const auto b = bytes_of(code(send));
  if (!capture.empty()) {
    std::FILE* f = std::fopen(capture.c_str(), "wb");
    if (!f) return 2;
    std::fwrite(b.data(), 1, b.size(), f);
    std::fclose(f);
  }
  const auto sent = Clock::now();
  lcm.publish(channel, b.data(), static_cast<unsigned>(b.size()));
  flood_some(flood - flood / 2);
  const auto until = sent + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
  while (!heard.got && !expect.empty() && Clock::now() < until) lcm.handleTimeout(5);
  if (expect.empty()) return 0;
  if (!heard.got) {
    std::printf("no event\n");
    return 1;
  }
  std::printf("latency_ms %.2f\n", std::chrono::duration<double, std::milli>(heard.at - sent).count());
  return 0;
}
