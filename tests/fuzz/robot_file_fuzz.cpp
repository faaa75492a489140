// libFuzzer target: the robot-file loader (YAML → validated Robot). Any input must come back as a
// robot or as an error with a key and a reason: no crash, no sanitizer report, no exception escaping.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cdpr/host/config/robot_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const cdpr::host::Result<cdpr::host::RobotFile> r = cdpr::host::parse_robot_yaml(text, "<fuzz>");
  if (r) {
    if (!cdpr::validate_robot(r->robot).ok()) std::abort();  // the loader returned what validation refuses
    // What it accepted it can write and read back.
    const cdpr::host::Result<cdpr::host::RobotFile> again =
        cdpr::host::parse_robot_yaml(cdpr::host::robot_to_yaml(r->robot), "<again>");
    if (!again || again->robot.n != r->robot.n) std::abort();
  } else if (r.error().message.empty()) {
    std::abort();  // a refusal must say why
  }
  return 0;
}
