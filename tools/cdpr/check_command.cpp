// `cdpr check --robot FILE`: is the robot file valid? Prints "ok" and the loader's warnings, or the
// file, key and reason, exiting 2 (the systemd unit runs it before winch-controller so that an
// invalid file is refused with the reason in the journal).
#include <cstdio>
#include <memory>

#include "cdpr/host/config/robot_file.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

namespace cdpr::cli {

void add_check_command(CLI::App& app, int& exit_code) {
  auto path = std::make_shared<std::string>();
  auto out = std::make_shared<Output>();
  CLI::App* cmd = app.add_subcommand("check", "validate a robot file (exit 2 with the reason when it is not valid)");
  cmd->add_option("--robot", *path, "robot file (YAML)")->required();
  cmd->add_flag("--json", out->json, "machine-readable output");
  cmd->callback([path, out, &exit_code] {
    const host::Result<host::RobotFile> r = host::load_robot_file(*path);
    if (!r) {  // once (it was printed twice: a line of its own, then the error)
      exit_code = fail(*out, host::Error{r.error().status, "invalid robot file: " + r.error().message});
      return;
    }
    for (const std::string& w : r->warnings) std::fprintf(stderr, "warning: %s: %s\n", path->c_str(), w.c_str());
    if (out->json) {
      nlohmann::json j{{"status", "ok"},          {"error", ""},
                       {"name", r->robot.name},   {"cables", r->robot.n},
                       {"warnings", r->warnings}, {"winch_given", r->winch_given}};
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("%s: ok (%s, %d cables%s)\n", path->c_str(), r->robot.name, r->robot.n,
                  r->winch_given ? "" : "; some cables have no winch entry: defaults, not for real drives");
    }
    exit_code = 0;
  });
}

}  // namespace cdpr::cli
