// A program's identity (the controller's, or a simulation's): an Ed25519 key pair (libsodium
// crypto_sign). Why a public-key signature here and a keyed MAC for commands (command_auth.hpp):
// what the controller publishes (its nonce, its events and plans, the answers to commands) must be
// checked by people and tools that hold no secret of the controller's: cdpr-command, the log tool,
// lcm-spy. With a MAC under each operator's key every message would carry one MAC per operator
// and the log tool would need an operator's secret to check one. A signature is verified by anyone with the public key,
// and the controller signs at the rate it chooses to publish (tens a second). Commands go the other way: there a bad
// datagram must cost the controller little (a keyed BLAKE2b, about 1 us, never an Ed25519 verification, about 50 us),
// and the controller holds each operator's key anyway.
//
// The identity binds commands to one controller: a command's MAC covers the controller's public
// key, so a command signed for robot A is refused by robot B even when both share the operator's
// key and channel prefix; and an operator's cdpr-command pins the controller it talks to
// (--controller FILE.pub): a nonce or an answer signed by another identity is foreign.
//
// Files: `cdpr keygen --controller --out F` writes F (the secret seed, 0600, never overwritten) and
// F.pub (the public key, 0644). Both are one line of text, "cdpr-controller-identity ed25519 HEX"
// and "cdpr-controller ed25519 HEX", after optional # comments.
//
// Signed messages (nonce_t, event_t, plan_t) end with the same fields: int64 run (the run's random
// id), int64 sequence (increasing over every signed message of the run), int64 nonce (the command
// nonce current when signed), byte signature[64]. The signature covers "cdpr-signed-v1", the
// channel's length (one byte) and name, and the whole encoding but its last 64 bytes (the type's
// fingerprint included): a message moved to another channel, or of another type, does not verify.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "cdpr/host/error.hpp"

namespace cdpr::host::auth {

inline constexpr std::size_t kPublicKeyBytes = 32;
inline constexpr std::size_t kSignatureBytes = 64;
inline constexpr int kSignedTrailerBytes = 3 * 8 + static_cast<int>(kSignatureBytes);

using PublicKey = std::array<std::uint8_t, kPublicKeyBytes>;

struct Identity {
  PublicKey public_key{};
  std::array<std::uint8_t, 64> secret_key{};  // libsodium's (seed and public key)
};

// A new identity from randombytes (a simulation without --identity: a new one every start).
Identity ephemeral_identity();
// Writes a new identity: `path` (secret, O_EXCL, 0600) and `path`.pub (public, 0644).
Result<Identity> write_new_identity(const std::string& path);
// A secret identity file (read_bounded_file: regular, owned by this user or root, at most 0640).
Result<Identity> load_identity(const std::string& path);
// A public identity: "ed25519:HEX", 64 hex digits, or a file holding "cdpr-controller ed25519 HEX"
// (a .pub file, or the secret file itself: its public half is derived).
Result<PublicKey> load_public_identity(const std::string& file_or_hex);
std::string hex(const std::uint8_t* bytes, std::size_t n);
inline std::string hex(const PublicKey& k) {
  return hex(k.data(), k.size());
}
// The first 8 bytes of the public key in hex: how a person tells identities apart in a line.
std::string fingerprint(const PublicKey& k);

// The trailer of a signed message.
struct SignedTrailer {
  std::int64_t run = 0, sequence = 0, nonce = 0;
};
enum class SignatureCheck { kOk, kUnsigned, kForeign, kMalformed };
const char* signature_check_name(SignatureCheck c);  // "signed", "unsigned", "not signed by ..."

// Whether `data` (a whole encoded message on `channel`) carries a valid signature by `key`:
// kUnsigned when its signature bytes are all zero, kForeign when it does not verify (forged,
// altered, another identity's, or moved to another channel), kMalformed when too short.
SignatureCheck verify_signed(const PublicKey& key, const std::string& channel, const std::uint8_t* data, int size,
                             SignedTrailer* trailer = nullptr);

// Signs what a program publishes. Thread-safe: the sequence is atomic, libsodium's signing is pure.
class Signer {
 public:
  explicit Signer(const Identity& identity);  // draws the run id
  const PublicKey& public_key() const { return identity_.public_key; }
  std::int64_t run() const { return run_; }
  void set_nonce(std::int64_t nonce) { nonce_.store(nonce, std::memory_order_relaxed); }
  std::int64_t nonce() const { return nonce_.load(std::memory_order_relaxed); }
  // Fills the trailer (run, the next sequence, the current nonce) of the encoded message in place
  // and signs it; false when it is shorter than a trailer.
  bool sign(const std::string& channel, std::uint8_t* data, int size);

 private:
  Identity identity_;
  std::int64_t run_ = 0;
  std::atomic<std::int64_t> sequence_{0}, nonce_{0};
};

}  // namespace cdpr::host::auth
