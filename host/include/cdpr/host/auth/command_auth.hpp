// Authenticated commands (libsodium; no cryptography of our own).
//
// A key is 32 random bytes in a file of its own (`cdpr keygen --out FILE`: mode 0600, never
// overwritten); a key file of another size, or readable or writable beyond its owner and group
// (mode more open than 0640), is refused. The key's id (a keyed BLAKE2b of a fixed label, 8 bytes)
// is the command's `sender`.
//
// A command carries its sender, a counter that increases with each of the sender's commands, the
// receiving program's nonce, and a MAC: crypto_generichash (keyed BLAKE2b-256) over the channel name
// and the whole encoded command_t with the MAC's bytes zeroed. So a command is bound to its channel
// (a simulation's command is not a controller's), to one program run and one or two seconds of it
// (the nonce is fresh every second and at every start: a replay after a restart meets a nonce it
// never saw, with no state kept across the restart), and to its place in the sender's sequence (per
// nonce, a counter at most the last one accepted is a replay). The sender's clock is never trusted.
//
// The Verifier names the first check a datagram fails; each is counted. It works on the raw bytes
// (no decode, no heap): a datagram larger than kMaxCommandBytes is dropped before anything else.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cdpr/command_t.hpp"
#include "cdpr/host/error.hpp"

namespace cdpr::host::auth {

inline constexpr std::size_t kKeyBytes = 32;
inline constexpr std::size_t kMacBytes = 32;
// A command's encoding is about 200 bytes (two short strings); anything beyond this is not one.
inline constexpr int kMaxCommandBytes = 512;
inline constexpr int kMaxKeys = 8;

struct Key {
  std::array<std::uint8_t, kKeyBytes> bytes{};
  std::int64_t id = 0;  // the command's sender
};

// libsodium's initialisation (idempotent); false when the library cannot start.
bool init();
// The key's id (never 0: 0 is "unauthenticated").
std::int64_t key_id(const std::array<std::uint8_t, kKeyBytes>& bytes);
// A new key file: 32 bytes of randombytes_buf, created with O_EXCL (an existing file, or a link,
// is refused, never overwritten), mode 0600.
Result<Key> write_new_key(const std::string& path);
// A key file: a regular file of exactly 32 bytes, mode at most 0640.
Result<Key> load_key(const std::string& path);

// The MAC of an encoded command (whose mac bytes are taken as zero) on a channel.
bool compute_mac(const Key& key, const std::string& channel, const std::uint8_t* data, int size,
                 std::uint8_t mac[kMacBytes]);
// Signs a command for `channel`: sets sender, counter, nonce, mac_length and mac, and returns the
// encoding to publish (publish(channel, bytes.data(), bytes.size())).
std::vector<std::uint8_t> sign(const Key& key, const std::string& channel, std::int64_t counter, std::int64_t nonce,
                               cdpr::command_t& cmd);

enum class Check : int {
  kOk = 0,
  kOversized,        // larger than kMaxCommandBytes: dropped unread
  kMalformed,        // not a command_t of this version
  kUnknownSender,    // no key of this sender (or an unauthenticated command)
  kTruncatedMac,     // a MAC shorter than kMacBytes, or the datagram ends inside it
  kBadMac,           // the MAC does not match (forged, altered, or another key)
  kWrongChannel,     // the MAC is right for the other prefix's channel (CDPR_SIM_ <-> CDPR_)
  kStaleNonce,       // neither the current nor the previous nonce (a replay, also after a restart)
  kReplayedCounter,  // the sender's counter did not increase (a replay within the nonce's life)
};
inline constexpr int kChecks = 9;
const char* check_name(Check c);  // "unknown sender", "bad MAC", ...

// Where the fields of an encoded command_t sit (offsets into the datagram), or ok = false.
struct Layout {
  bool ok = false;
  int sender = 0, counter = 0, nonce = 0, mac_length = 0, mac = 0, end = 0;
};
Layout command_layout(const std::uint8_t* data, int size);

// The program's side: its keys, its nonces, each sender's last counters. One thread calls verify()
// and rotate(); the counts may be read from any.
class Verifier {
 public:
  // `channel`: the COMMAND channel this program listens on (prefix + "COMMAND"). Draws the first nonce.
  explicit Verifier(std::string channel);
  // A fixed first nonce (then previous = 0, never sent): for fuzzers and tests that sign in advance.
  Verifier(std::string channel, std::int64_t first_nonce);
  Error add_key(const Key& key);
  int keys() const { return keys_; }

  // A fresh random nonce; the current one becomes the previous (still accepted).
  void rotate();
  std::int64_t nonce() const { return current_; }
  std::int64_t previous_nonce() const { return previous_; }

  // Every check on the raw datagram, in order: size, layout, sender, MAC length, MAC (and, when it
  // fails, whether it is the other prefix's), nonce, counter. Accepting records the counter.
  Check verify(const void* data, int size);
  std::uint64_t count(Check c) const { return counts_[static_cast<int>(c)].load(); }

 private:
  struct Sender {
    Key key;
    std::int64_t last_current = 0, last_previous = 0;
    bool seen_current = false, seen_previous = false;
  };
  Check check(const std::uint8_t* data, int size);
  std::string channel_, other_channel_;
  std::array<Sender, kMaxKeys> senders_{};
  int keys_ = 0;
  std::int64_t current_ = 0, previous_ = 0;
  std::array<std::atomic<std::uint64_t>, kChecks> counts_{};
};

// The other program kind's channel: CDPR_SIM_X <-> CDPR_X ("" when neither prefix).
std::string other_prefix_channel(const std::string& channel);

}  // namespace cdpr::host::auth
