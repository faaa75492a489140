// CommandListener's keys: the --command-key files and the --operators file, read at start and again
// on SIGHUP (a key that is gone is revoked), and the audit log of every command.
#include <signal.h>

#include <cstdio>

#include "cdpr/host/auth/operators.hpp"
#include "cdpr/host/lcm/command_listener.hpp"

namespace cdpr::host {

// ---- keys, their reload, the audit -------------------------------------------------------------------

namespace {
std::atomic<bool> g_reload{false};
extern "C" void on_sighup(int) {
  g_reload.store(true);
}
const char* kind_name(std::int8_t c) {
  switch (c) {
    case cdpr::command_t::MOVE:
      return "MOVE";
    case cdpr::command_t::STOP:
      return "STOP";
    case cdpr::command_t::QUICK_STOP:
      return "QUICK_STOP";
    case cdpr::command_t::RESET:
      return "RESET";
    case cdpr::command_t::SHUTDOWN:
      return "SHUTDOWN";
    case cdpr::command_t::ENABLE:
      return "ENABLE";
    default:
      return "?";
  }
}
}  // namespace

std::atomic<bool>& CommandListener::reload_requested() {
  return g_reload;
}

void CommandListener::install_reload_signal() {
  struct sigaction sa {};
  sa.sa_handler = on_sighup;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGHUP, &sa, nullptr);
}

Result<std::vector<auth::Key>> CommandListener::load_configured_keys(const TelemetryConfig& config) {
  std::vector<auth::Key> keys;
  for (const std::string& f : config.command_keys) {
    auto key = auth::load_key(f);
    if (!key.ok()) return make_error(key.error().status, "--command-key: " + key.error().message);
    keys.push_back(*key);
  }
  if (!config.operators_path.empty()) {
    auto ops = auth::load_operators(config.operators_path);
    if (!ops) return make_error(ops.error().status, "--operators: " + ops.error().message);
    for (const auth::Key& k : *ops) {
      for (const auth::Key& have : keys)
        if (have.id == k.id)
          return make_error(Status::kInvalidArgument, "--operators: " + k.name + "'s key is also a --command-key");
      keys.push_back(k);
    }
  }
  return keys;
}

// SIGHUP: the key files and the operators file read again; a key that is gone is revoked. A file
// that cannot be read leaves the keys as they were (said in the journal and the audit log): a typo
// never leaves the robot with nobody who can stop it.
void CommandListener::reload() {
  auto keys = load_configured_keys(telemetry_->config());
  if (!keys) {
    audit_.write("reload refused, the " + std::to_string(security_.keys.size()) +
                 " keys stay as they were: " + keys.error().message);
    return;
  }
  if (Error e = verifier_->set_keys(*keys)) {
    audit_.write("reload refused, the keys stay as they were: " + e.message);
    return;
  }
  std::string revoked;
  for (const auth::Key& old : security_.keys) {
    bool kept = false;
    for (const auth::Key& k : *keys) kept = kept || k.id == old.id;
    if (!kept) revoked += (revoked.empty() ? "" : ", ") + old.name;
  }
  std::string now;
  for (const auth::Key& k : *keys) now += (now.empty() ? "" : "; ") + k.name + ": " + auth::permissions_text(k.may);
  security_.keys = *keys;
  audit_.write("keys reloaded (SIGHUP): " + (now.empty() ? std::string("none") : now) +
               (revoked.empty() ? "" : "; revoked: " + revoked));
}

void CommandListener::audit_line(const Claim& to, const std::string& what) {
  char sender[24];
  std::snprintf(sender, sizeof sender, "%016llx", static_cast<unsigned long long>(to.to.sender));
  const std::string who = !to.who.empty()                           ? to.who + " (" + sender + ")"
                          : to.to.sender == 0 && security_.insecure ? std::string("unauthenticated")
                                                                    : std::string("unknown sender ") + sender;
  audit_.write(who + " " + kind_name(to.to.command) + " #" + std::to_string(to.to.counter) + ": " + what);
}

}  // namespace cdpr::host
