// libFuzzer target: the LCM COMMAND decoder (cdpr::command_t bytes → a command, and for a goal a
// validated MoveRequest), as the listener runs it on every message. Malformed bytes are refused with a
// reason; an accepted goal is finite. Built with -DCDPR_WRITE_SEEDS it is a program that writes the
// seed corpus (valid encoded commands) instead.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cdpr/command_t.hpp"
#include "cdpr/host/lcm/command_listener.hpp"

#ifndef CDPR_WRITE_SEEDS
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cdpr::host::MoveDefaults defaults;
  for (int cables = 2; cables <= 5; cables += 3) {
    cdpr::command_t cmd;
    cdpr::MoveRequest req;
    std::string why;
    const cdpr::Status st = cdpr::host::decode_command(data, static_cast<int>(size), cables, defaults, cmd, req, why);
    if (st != cdpr::Status::kOk) {
      if (why.empty()) std::abort();  // a refusal names its reason
      continue;
    }
    if (cmd.command == cdpr::command_t::MOVE &&
        (!req.to.allFinite() || !std::isfinite(req.T) || !std::isfinite(req.alpha) || !(req.T > 0.0)))
      std::abort();  // an accepted goal is finite
  }
  return 0;
}
#else
int main(int argc, char** argv) {
  if (argc < 2) return 2;
  std::vector<cdpr::command_t> seeds(4);
  seeds[0].command = cdpr::command_t::MOVE;
  const double goal[6] = {1.82, 0.55, -0.37, 0, 0, 0};
  for (int k = 0; k < 6; ++k) seeds[0].goal[k] = goal[k];
  seeds[0].law = "is";
  seeds[0].shaper = "multi";
  seeds[0].T = 1.5;
  seeds[0].alpha = 0.2;
  seeds[1] = seeds[0];
  seeds[1].law = "std-long";
  seeds[1].shaper = "band";
  seeds[2].command = cdpr::command_t::STOP;
  seeds[3].command = cdpr::command_t::SHUTDOWN;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(seeds[i].getEncodedSize()));
    seeds[i].encode(buf.data(), 0, static_cast<int>(buf.size()));
    const std::string path = std::string(argv[1]) + "/seed-" + std::to_string(i);
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 1;
    std::fwrite(buf.data(), 1, buf.size(), f);
    std::fclose(f);
  }
  return 0;
}
#endif
