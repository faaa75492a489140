// `cdpr check --robot FILE`: is the robot file valid, and every file it names (each winch's vendor
// EDS, read as winch-controller reads it: a regular file within the size cap, parsed whole; whether
// it has the objects the master writes and maps is checked by the program before bring-up, with its
// --rate and --packed, which this check does not know)?
// Prints "ok" and the loader's warnings, or the file, key and reason, exiting 2 (the systemd unit
// runs it before winch-controller so that an invalid file is refused with the reason in the journal).
// With --json it also prints the robot as loaded (`geometry`: angle convention, platform, each
// cable's pulley frame and attachment), which tools/foxglove draws the robot from: any format the
// loader reads, checked the same way.
#include <cstdio>
#include <memory>

#include "cdpr/host/canopen/device_description.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

namespace cdpr::cli {
namespace {
nlohmann::json vec3(const Vec3<double>& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json geometry_json(const Robot& robot) {
  nlohmann::json cables = nlohmann::json::array();
  for (int i = 0; i < robot.n; ++i) {
    const Cable& c = robot.cables[i];
    cables.push_back({{"name", c.name},
                      {"d", vec3(c.d)},
                      {"radius", c.radius},
                      {"x", vec3(c.x)},
                      {"y", vec3(c.y)},
                      {"z", vec3(c.z)},
                      {"attachment", vec3(c.attachment)}});
  }
  return {{"angles", robot.angles == AngleConvention::kZyx ? "zyx" : "xyz"},
          {"gravity", vec3(robot.gravity)},
          {"mass", robot.mass},
          {"com", vec3(robot.com)},
          {"cables", cables}};
}
}  // namespace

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
    for (const std::string& eds : r->winch_eds) {  // what the program reads before bring-up
      if (eds.empty()) continue;
      const auto d = host::canopen::load_device_description(eds);
      if (!d) {
        exit_code = fail(*out, host::Error{d.error().status, "invalid robot file: winch.eds: " + d.error().message});
        return;
      }
    }
    for (const std::string& w : r->warnings) std::fprintf(stderr, "warning: %s: %s\n", path->c_str(), w.c_str());
    if (out->json) {
      nlohmann::json j{{"status", "ok"},
                       {"error", ""},
                       {"name", r->robot.name},
                       {"cables", r->robot.n},
                       {"warnings", r->warnings},
                       {"winch_given", r->winch_given},
                       {"geometry", geometry_json(r->robot)}};
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("%s: ok (%s, %d cables%s)\n", path->c_str(), r->robot.name, r->robot.n,
                  r->winch_given ? "" : "; some cables have no winch entry: defaults, not for real drives");
    }
    exit_code = 0;
  });
}

}  // namespace cdpr::cli
