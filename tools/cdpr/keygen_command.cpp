// `cdpr keygen --out FILE --name NAME`: a new operator's command key (32 random bytes from libsodium's
// randombytes_buf, the one-line text file "cdpr-operator-key NAME HEX", mode 0600). The operator keeps
// it (cdpr-command --key FILE); the controller is given a copy in its operators file (or
// --command-key FILE). `cdpr keygen --controller --out FILE`: a controller's identity (Ed25519): FILE
// (secret, 0600: winch-controller --identity FILE) and FILE.pub (public, 0644: what operators pin,
// cdpr-command --controller FILE.pub). An existing file is never overwritten.
#include <cinttypes>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/auth/identity.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

namespace cdpr::cli {

namespace {

struct KeygenOptions {
  std::string path, name;
  bool controller = false;
  Output out;
};

int write_operator_key(const KeygenOptions& o) {
  const auto key = host::auth::write_new_key(o.path, o.name);
  if (!key.ok()) return fail(o.out, key.error());
  char sender[17];
  std::snprintf(sender, sizeof sender, "%016llx", static_cast<unsigned long long>(key->id));
  if (o.out.json)
    std::printf("%s\n",
                nlohmann::json{{"status", "ok"}, {"error", ""}, {"path", o.path}, {"name", o.name}, {"sender", sender}}
                    .dump(2)
                    .c_str());
  else
    std::printf("%s: a new command key of %s (sender %s), mode 0600\n", o.path.c_str(), o.name.c_str(), sender);
  return 0;
}

int write_identity(const KeygenOptions& o) {
  const auto id = host::auth::write_new_identity(o.path);
  if (!id.ok()) return fail(o.out, id.error());
  const std::string pub = "ed25519:" + host::auth::hex(id->public_key);
  if (o.out.json)
    std::printf(
        "%s\n",
        nlohmann::json{
            {"status", "ok"}, {"error", ""}, {"path", o.path}, {"public_path", o.path + ".pub"}, {"identity", pub}}
            .dump(2)
            .c_str());
  else
    std::printf(
        "%s: a new controller identity (mode 0600; winch-controller --identity %s)\n%s.pub: its public key "
        "%s (operators: cdpr-command --controller %s.pub)\n",
        o.path.c_str(), o.path.c_str(), o.path.c_str(), pub.c_str(), o.path.c_str());
  return 0;
}

}  // namespace

void add_keygen_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<KeygenOptions>();
  CLI::App* cmd = app.add_subcommand(
      "keygen", "a new operator key (--name NAME) or a controller identity (--controller); never overwrites");
  cmd->add_option("--out", o->path, "the file to create (with --controller also FILE.pub)")->required();
  auto* name = cmd->add_option(
      "--name", o->name, "the operator's name (1-32 of A-Z a-z 0-9 _ . -; default: the file's name without .key)");
  auto* controller =
      cmd->add_flag("--controller", o->controller, "a controller's identity (Ed25519) instead of an operator key");
  name->excludes(controller);
  cmd->add_flag("--json", o->out.json, "machine-readable output");
  cmd->callback([o, &exit_code] {
    if (!o->controller && o->name.empty()) o->name = host::auth::default_key_name(o->path);
    exit_code = o->controller ? write_identity(*o) : write_operator_key(*o);
  });
}

}  // namespace cdpr::cli
