// `cdpr dcf --robot FILE --out DIR`: one CiA 306 DCF per drive of what the master configures at
// bring-up (DIR/<robot>-<cable>.dcf), from the master's own writes (host/canopen), on the drive's
// EDS: the vendor's that its winch names (winch.eds), or the virtual drive's, which is written to
// DIR as well. A drive whose EDS lacks an object the master writes or maps is refused (exit 2).
#include <sys/stat.h>

#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "cdpr/host/app/winch_limit_options.hpp"
#include "cdpr/host/canopen/drive_configuration.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

namespace cdpr::cli {

using host::Result;

namespace {
struct DcfOptions {
  std::string robot, out;
  double rate = host::kDefaultControlRate;  // winch-controller's default SYNC rate
  // winch-controller's default winch limits (host/app ProgramOptions): the acceleration is the
  // quick-stop ramp 0x6085 the master writes.
  double max_speed = host::kDefaultMaxCableSpeed, max_accel = host::kDefaultMaxCableAccel;
  bool packed = false;
  double bitrate = 1e6;
  Output output;
};

int run_dcf(const DcfOptions& o) {
  const Result<host::RobotFile> loaded = host::load_robot_file(o.robot);
  if (!loaded) return fail(o.output, loaded.error());
  const host::RobotFile& r = *loaded;
  const bus::MasterConfig config =
      host::canopen::master_config_for(r.robot, o.rate, o.packed, bus::WinchLimits{o.max_speed, o.max_accel});
  auto configs = host::canopen::master_configuration(config);
  if (!configs) return fail(o.output, configs.error());
  auto checked = host::canopen::check_robot_drives(r, *configs);
  if (!checked) return fail(o.output, checked.error());
  if (::mkdir(o.out.c_str(), 0755) != 0 && errno != EEXIST)
    return fail(o.output, invalid(fmt::format("{}: cannot create the directory ({})", o.out, std::strerror(errno))));
  nlohmann::json files = nlohmann::json::array();
  bool builtin_used = false;
  for (std::size_t i = 0; i < configs->size(); ++i) {
    const host::canopen::DriveConfiguration& c = (*configs)[i];
    const std::string cable = r.robot.cables[c.drive].name;
    const std::string name = fmt::format("{}-{}.dcf", r.robot.name, cable);
    const std::string text = host::canopen::drive_dcf(checked->eds[i], c, name, "cable " + cable, r.robot.name,
                                                      static_cast<std::uint32_t>(o.bitrate / 1000));
    if (host::Error e = host::canopen::write_file_atomically(o.out + "/" + name, text)) return fail(o.output, e);
    builtin_used = builtin_used || checked->eds_file[i].empty();
    files.push_back({{"file", o.out + "/" + name},
                     {"cable", cable},
                     {"node_id", c.node},
                     {"eds", checked->eds_file[i].empty() ? host::canopen::kVirtualDriveEdsName : checked->eds_file[i]},
                     {"sdo_writes", c.writes.size()}});
    if (!o.output.json)
      std::printf("%s/%s: cable %s, node %d, %zu SDO writes\n", o.out.c_str(), name.c_str(), cable.c_str(), c.node,
                  c.writes.size());
  }
  if (builtin_used) {
    const std::string eds = o.out + "/" + host::canopen::kVirtualDriveEdsName;
    if (host::Error e = host::canopen::write_file_atomically(eds, host::canopen::virtual_drive_eds()))
      return fail(o.output, e);
    if (!o.output.json) std::printf("%s: the simulated drive's EDS\n", eds.c_str());
  }
  if (o.output.json)
    std::printf("%s\n", nlohmann::json{{"status", "ok"}, {"error", ""}, {"files", files}}.dump(2).c_str());
  return 0;
}
}  // namespace

void add_dcf_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DcfOptions>();
  CLI::App* cmd = app.add_subcommand("dcf", "write a CiA 306 DCF per drive: what the master configures at bring-up");
  cmd->add_option("--robot", o->robot, "robot file (YAML); a winch's eds: names its drive's EDS")->required();
  cmd->add_option("--out", o->out, "directory for the DCFs (created if missing)")->required();
  cmd->add_option("--rate", o->rate, "SYNC rate (Hz), as winch-controller --rate")
      ->check(CLI::Range(10.0, 4000.0))
      ->capture_default_str();
  cmd->add_flag("--packed", o->packed, "the packed PDO layout, as winch-controller --packed");
  host::add_winch_limit_options(*cmd, o->max_speed, o->max_accel,
                                ", as winch-controller (0x6085 from the acceleration)");
  cmd->add_option("--bitrate", o->bitrate, "CAN bit rate (bit/s), for [DeviceComissioning]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--json", o->output.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run_dcf(*o); });
}

}  // namespace cdpr::cli
