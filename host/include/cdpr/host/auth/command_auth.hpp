// Authenticated commands (libsodium; no cryptography of our own).
//
// One key per operator: 32 random bytes (`cdpr keygen --out FILE --name alice`: a one-line text
// file "cdpr-operator-key NAME HEX", mode 0600, never overwritten; a 32-byte file of raw bytes, as
// earlier versions wrote, is still read, named after the file). A key file is read only as
// read_bounded_file allows (regular, owned by this user or root, mode at most 0640, a FIFO or a
// device refused at once). The key's id (a keyed BLAKE2b of a fixed label, 8 bytes) is the
// command's `sender`; the name is for people (the audit log, refusals).
//
// A command carries its sender, a counter that increases with each of the sender's commands, the
// receiving program's nonce, and a MAC: crypto_generichash (keyed BLAKE2b-256) over a label, the
// receiving controller's identity (its Ed25519 public key, identity.hpp), the channel name and the
// whole encoded command_t with the MAC's bytes zeroed. So a command is bound to one controller (a
// command for robot A is refused by robot B even with the same key and prefix), to its channel, to
// one program run and one or two seconds of it (the nonce is fresh every second and at every start),
// and to its place in the sender's sequence: per sender, across nonces, a counter at most the last
// one accepted is a replay (an older MOVE is refused after a newer STOP, also under the previous
// nonce). The sender's clock is never trusted.
//
// The Verifier names the first check a datagram fails; each is counted. It works on the raw bytes
// (no decode, no heap), cheapest first: size, layout, sender, MAC length, nonce, counter, and only
// then the one MAC (about 1 us): a datagram that fails an earlier check costs no cryptography.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cdpr/command_t.hpp"
#include "cdpr/host/auth/identity.hpp"
#include "cdpr/host/error.hpp"

namespace cdpr::host::auth {

inline constexpr std::size_t kKeyBytes = 32;
inline constexpr std::size_t kMacBytes = 32;
// A command's encoding is about 200 bytes (two short strings); anything beyond this is not one.
inline constexpr int kMaxCommandBytes = 512;
inline constexpr int kMaxKeys = 64;  // operators a controller accepts

// What a key's commands may do besides STOP and QUICK_STOP (always allowed to every known key).
inline constexpr unsigned kMayMove = 1, kMayReset = 2, kMayShutdown = 4, kMayEnable = 8;
inline constexpr unsigned kMayAll = kMayMove | kMayReset | kMayShutdown | kMayEnable;

struct Key {
  std::array<std::uint8_t, kKeyBytes> bytes{};
  std::int64_t id = 0;     // the command's sender
  std::string name;        // the operator's name (the key file's, else the file's name without .key)
  unsigned may = kMayAll;  // --command-key: all; the operators file says
};

// An operator's name: 1-32 of [A-Za-z0-9_.-].
bool valid_operator_name(const std::string& name);
// The name of a key without one: its file's name without the directory and ".key", made valid.
std::string default_key_name(const std::string& path);

// libsodium's initialisation (idempotent); false when the library cannot start.
bool init();
// The key's id (never 0: 0 is "unauthenticated").
std::int64_t key_id(const std::array<std::uint8_t, kKeyBytes>& bytes);
// A new key file for operator `name`: 32 bytes of randombytes_buf, created with O_EXCL (an existing
// file, or a link, is refused, never overwritten), mode 0600.
Result<Key> write_new_key(const std::string& path, const std::string& name);
// A key file (either format), checked as read_bounded_file does.
Result<Key> load_key(const std::string& path);

// The MAC of an encoded command (whose mac bytes are taken as zero) for the controller `controller`
// on a channel.
bool compute_mac(const Key& key, const PublicKey& controller, const std::string& channel, const std::uint8_t* data,
                 int size, std::uint8_t mac[kMacBytes]);
// Signs a command for `controller` on `channel`: sets sender, counter, nonce, mac_length and mac,
// and returns the encoding to publish (publish(channel, bytes.data(), bytes.size())).
std::vector<std::uint8_t> sign(const Key& key, const PublicKey& controller, const std::string& channel,
                               std::int64_t counter, std::int64_t nonce, cdpr::command_t& cmd);

enum class Check : int {
  kOk = 0,
  kOversized,        // larger than kMaxCommandBytes: dropped unread
  kMalformed,        // not a command_t of this version
  kUnknownSender,    // no key of this sender (or an unauthenticated command)
  kTruncatedMac,     // a MAC shorter than kMacBytes, or the datagram ends inside it
  kStaleNonce,       // neither the current nor the previous nonce (a replay, after a restart, another program's)
  kReplayedCounter,  // the sender's counter did not increase (a replay, or an older command after a newer)
  kBadMac,           // the MAC does not match (forged, altered, another key, another controller or channel)
};
inline constexpr int kChecks = 8;
const char* check_name(Check c);  // "unknown sender", "bad MAC", ...

// Where the fields of an encoded command_t sit (offsets into the datagram), or ok = false.
struct Layout {
  bool ok = false;
  int sender = 0, counter = 0, nonce = 0, mac_length = 0, mac = 0, end = 0;
};
Layout command_layout(const std::uint8_t* data, int size);

// The program's side: its keys, its nonces, each sender's last counter. One thread calls verify(),
// rotate() and set_keys(); the counts may be read from any.
class Verifier {
 public:
  // `channel`: the COMMAND channel this program listens on (prefix + "COMMAND"); `controller`: this
  // program's identity. Draws the first nonce.
  Verifier(std::string channel, const PublicKey& controller);
  // A fixed first nonce (then previous = 0, never sent): for fuzzers and tests that sign in advance.
  Verifier(std::string channel, const PublicKey& controller, std::int64_t first_nonce);
  Error add_key(const Key& key);
  // Replaces the keys (a reload): a sender that stays keeps its last counter (no replay window
  // opens by reloading), one that goes is refused from now on as an unknown sender.
  Error set_keys(const std::vector<Key>& keys);
  int keys() const { return keys_; }

  // A fresh random nonce; the current one becomes the previous (still accepted).
  void rotate();
  std::int64_t nonce() const { return current_; }
  std::int64_t previous_nonce() const { return previous_; }

  // Every check on the raw datagram, in order (see above). Accepting records the counter. `who`
  // (when not null) is set to the sender's key when the sender is known, else null.
  Check verify(const void* data, int size, const Key** who = nullptr);
  // Also checks a datagram that arrived on another channel of this program (the stop lane): the
  // MAC is over `channel`.
  Check verify_on(const std::string& channel, const void* data, int size, const Key** who = nullptr);
  std::uint64_t count(Check c) const { return counts_[static_cast<int>(c)].load(); }
  // The last counter accepted from `sender` (0 when none): said in a "replayed counter" refusal so
  // that the sender's client can go on from there (its clock was behind).
  std::int64_t last_counter(std::int64_t sender) const;

 private:
  struct Sender {
    Key key;
    std::int64_t last = 0;
    bool seen = false;
  };
  Check check(const std::string& channel, const std::uint8_t* data, int size, const Key** who);
  std::string channel_;
  PublicKey controller_{};
  std::array<Sender, kMaxKeys> senders_{};
  int keys_ = 0;
  std::int64_t current_ = 0, previous_ = 0;
  std::array<std::atomic<std::uint64_t>, kChecks> counts_{};
};

}  // namespace cdpr::host::auth
