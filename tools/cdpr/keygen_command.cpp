// `cdpr keygen --out FILE`: a new command key (32 random bytes from libsodium's randombytes_buf, mode
// 0600). An existing file is never overwritten. winch-controller and cdpr-sim take it as
// --command-key FILE, cdpr-command as --key FILE; the key's id (printed) is the commands' sender.
#include <cinttypes>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cdpr/host/auth/command_auth.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

namespace cdpr::cli {

void add_keygen_command(CLI::App& app, int& exit_code) {
  auto path = std::make_shared<std::string>();
  auto out = std::make_shared<Output>();
  CLI::App* cmd = app.add_subcommand("keygen", "a new command key file (32 random bytes, mode 0600; never overwrites)");
  cmd->add_option("--out", *path, "the key file to create")->required();
  cmd->add_flag("--json", out->json, "machine-readable output");
  cmd->callback([path, out, &exit_code] {
    const auto key = host::auth::write_new_key(*path);
    if (!key.ok()) {
      exit_code = fail(*out, status_name(key.error().status), key.error().message);
      return;
    }
    const unsigned long long id = static_cast<unsigned long long>(key->id);
    char sender[17];
    std::snprintf(sender, sizeof sender, "%016llx", id);
    if (out->json)
      std::printf("%s\n",
                  nlohmann::json{{"status", "ok"}, {"error", ""}, {"path", *path}, {"sender", sender}}.dump(2).c_str());
    else
      std::printf("%s: a new command key (sender %016llx), mode 0600\n", path->c_str(), id);
    exit_code = 0;
  });
}

}  // namespace cdpr::cli
