// The cost of a datagram on the COMMAND channel to the verifier (host/auth), per kind of bad one,
// and of the controller's signature (identity.hpp): what a flood costs the listener per datagram,
// and what signing each answer costs the publisher. Figures for docs/simulation-and-lcm.md.
#include <benchmark/benchmark.h>

#include <vector>

#include "cdpr/command_t.hpp"
#include "cdpr/host/auth/command_auth.hpp"
#include "cdpr/host/auth/identity.hpp"

namespace cdpr::host::auth {
namespace {

const std::string kChannel = "CDPR_COMMAND";

Key key_of(unsigned char fill) {
  Key k;
  for (auto& b : k.bytes) b = fill++;
  k.id = key_id(k.bytes);
  return k;
}

cdpr::command_t a_reset() {
  cdpr::command_t c{};
  c.command = cdpr::command_t::RESET;
  return c;
}

// range(0): 0 unknown sender, 1 stale nonce, 2 replayed counter, 3 bad MAC (known sender, live nonce,
// fresh counter: the one MAC), 4 a good command (the MAC and the record).
void BM_VerifyDatagram(benchmark::State& state) {
  const Identity id = ephemeral_identity();
  Verifier v(kChannel, id.public_key);
  const Key key = key_of(1);
  if (v.add_key(key)) return;
  const int kind = static_cast<int>(state.range(0));
  const Key stranger = key_of(99);
  cdpr::command_t c = a_reset();
  std::int64_t counter = 1000;
  std::vector<std::uint8_t> d =
      sign(kind == 0 ? stranger : key, id.public_key, kChannel, counter, kind == 1 ? 12345 : v.nonce(), c);
  if (kind == 2 && v.verify(d.data(), static_cast<int>(d.size())) != Check::kOk) state.SkipWithError("setup");
  if (kind == 3) d.back() ^= 0xff;
  for (auto _ : state) {
    if (kind == 4) {
      state.PauseTiming();
      d = sign(key, id.public_key, kChannel, ++counter, v.nonce(), c);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(v.verify(d.data(), static_cast<int>(d.size())));
  }
  state.SetLabel(kind == 0   ? "unknown sender"
                 : kind == 1 ? "stale nonce"
                 : kind == 2 ? "replayed counter"
                 : kind == 3 ? "bad MAC"
                             : "good");
}
BENCHMARK(BM_VerifyDatagram)->DenseRange(0, 4);

void BM_SignAnswer(benchmark::State& state) {
  Signer signer(ephemeral_identity());
  std::vector<std::uint8_t> msg(200 + kSignedTrailerBytes, 0x5a);
  for (auto _ : state) benchmark::DoNotOptimize(signer.sign("CDPR_EVENTS", msg.data(), static_cast<int>(msg.size())));
}
BENCHMARK(BM_SignAnswer);

void BM_VerifyAnswer(benchmark::State& state) {
  const Identity id = ephemeral_identity();
  Signer signer(id);
  std::vector<std::uint8_t> msg(200 + kSignedTrailerBytes, 0x5a);
  signer.sign("CDPR_EVENTS", msg.data(), static_cast<int>(msg.size()));
  for (auto _ : state)
    benchmark::DoNotOptimize(verify_signed(id.public_key, "CDPR_EVENTS", msg.data(), static_cast<int>(msg.size())));
}
BENCHMARK(BM_VerifyAnswer);

}  // namespace
}  // namespace cdpr::host::auth

BENCHMARK_MAIN();
