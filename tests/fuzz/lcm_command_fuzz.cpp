// libFuzzer target: what the listener runs on every COMMAND datagram: the verifier (host/auth: size,
// layout, sender, MAC, nonce, counter) and the decoder (cdpr::command_t bytes → a command, and for a
// goal a validated MoveRequest). Malformed bytes are refused with a reason; an accepted goal is
// finite and within the bounds; a datagram accepted once is a replay the second time. The seeds are
// signed with the fuzzer's own key and nonce (valid MACs), so mutations start past the MAC check.
// Built with -DCDPR_WRITE_SEEDS it is a program that writes the seed corpus instead.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cdpr/command_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/lcm/command_decode.hpp"
#include "cdpr/host/lcm/move_bounds.hpp"

namespace {

constexpr std::int64_t kNonce = 0x5eed5eed5eed5eedLL;
const char* const kChannel = "CDPR_COMMAND";

cdpr::host::auth::Key fuzz_key() {
  cdpr::host::auth::Key k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(0xa0 + i);
  k.id = cdpr::host::auth::key_id(k.bytes);
  return k;
}

// The controller the seeds are signed for (a fixed identity: the MAC binds it).
cdpr::host::auth::PublicKey fuzz_controller() {
  cdpr::host::auth::PublicKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0x30 + i);
  return k;
}

}  // namespace

#ifndef CDPR_WRITE_SEEDS
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using cdpr::host::auth::Check;
  static const cdpr::host::auth::Key key = fuzz_key();
  cdpr::host::auth::Verifier verifier(kChannel, fuzz_controller(), kNonce);
  if (verifier.add_key(key)) std::abort();
  const Check first = verifier.verify(data, static_cast<int>(size));
  if (first == Check::kOk) {
    if (verifier.verify(data, static_cast<int>(size)) != Check::kReplayedCounter) std::abort();  // no replay
    if (size > static_cast<std::size_t>(cdpr::host::auth::kMaxCommandBytes)) std::abort();
  }
  if (first != Check::kOversized && size > static_cast<std::size_t>(cdpr::host::auth::kMaxCommandBytes)) std::abort();
  cdpr::host::MoveDefaults defaults;
  for (int cables = 2; cables <= 5; cables += 3) {
    cdpr::command_t cmd;
    cdpr::MoveRequest req;
    const cdpr::host::Error e = cdpr::host::decode_command(data, static_cast<int>(size), cables, defaults, cmd, req);
    if (e) {
      if (e.message.empty()) std::abort();  // a refusal names its reason
      continue;
    }
    namespace b = cdpr::host::bounds;
    if (cmd.command == cdpr::command_t::MOVE &&
        (!req.to.allFinite() || !std::isfinite(req.T) || !std::isfinite(req.alpha) || !(req.T >= b::kMinT) ||
         !(req.T <= b::kMaxT) || !(req.alpha <= b::kMaxAlpha)))
      std::abort();  // an accepted goal is finite and bounded
  }
  return 0;
}
#else
int main(int argc, char** argv) {
  if (argc < 2) return 2;
  std::vector<cdpr::command_t> seeds(6);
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
  seeds[4].command = cdpr::command_t::QUICK_STOP;
  seeds[5].command = cdpr::command_t::RESET;
  const cdpr::host::auth::Key key = fuzz_key();
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    // Signed with the fuzzer's key and nonce (the verifier accepts them), and one unsigned.
    for (int s = 0; s < 2; ++s) {
      std::vector<std::uint8_t> buf;
      if (s == 0) {
        buf = cdpr::host::auth::sign(key, fuzz_controller(), kChannel, static_cast<std::int64_t>(i + 1), kNonce,
                                     seeds[i]);
      } else {
        cdpr::command_t plain = seeds[i];
        plain.sender = plain.counter = plain.nonce = 0;
        plain.mac_length = 0;
        buf.resize(static_cast<std::size_t>(plain.getEncodedSize()));
        plain.encode(buf.data(), 0, static_cast<int>(buf.size()));
      }
      const std::string path = std::string(argv[1]) + "/seed-" + std::to_string(i) + (s == 0 ? "-signed" : "-plain");
      std::FILE* f = std::fopen(path.c_str(), "wb");
      if (!f || buf.empty()) return 1;
      std::fwrite(buf.data(), 1, buf.size(), f);
      std::fclose(f);
    }
  }
  return 0;
}
#endif
