#include "cdpr/host/auth/command_auth.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

namespace cdpr::host::auth {
namespace {

std::int64_t read_be64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v = (v << 8) | p[k];
  return static_cast<std::int64_t>(v);
}

std::int32_t read_be32(const std::uint8_t* p) {
  return static_cast<std::int32_t>((std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) |
                                   (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]));
}

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

bool init() {
  return sodium_init() >= 0;
}

std::int64_t key_id(const std::array<std::uint8_t, kKeyBytes>& bytes) {
  static const char kLabel[] = "cdpr command key id";
  std::uint8_t out[8];
  crypto_generichash(out, sizeof out, reinterpret_cast<const unsigned char*>(kLabel), sizeof kLabel - 1, bytes.data(),
                     bytes.size());
  const std::int64_t id = read_be64(out);
  return id == 0 ? 1 : id;  // 0 is "unauthenticated"
}

Result<Key> write_new_key(const std::string& path) {
  if (!init()) return make_error(Status::kInvalidArgument, "libsodium could not start (no random source?)");
  // O_EXCL: an existing file (or a symbolic link, even a dangling one) is never overwritten.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno == EEXIST)
      return make_error(Status::kInvalidArgument, path + ": exists; a key file is never overwritten (remove it first)");
    return make_error(Status::kInvalidArgument, path + ": cannot create: " + errno_text());
  }
  Key key;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  key.id = key_id(key.bytes);
  bool ok = ::fchmod(fd, 0600) == 0;  // whatever the umask left
  ok = ok && ::write(fd, key.bytes.data(), key.bytes.size()) == static_cast<ssize_t>(key.bytes.size());
  ok = ok && ::fsync(fd) == 0;
  const std::string why = errno_text();
  ::close(fd);
  if (!ok) {
    ::unlink(path.c_str());
    return make_error(Status::kInvalidArgument, path + ": cannot write the key: " + why);
  }
  return key;
}

Result<Key> load_key(const std::string& path) {
  if (!init()) return make_error(Status::kInvalidArgument, "libsodium could not start (no random source?)");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return make_error(Status::kInvalidArgument, path + ": cannot open the key file: " + errno_text());
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return make_error(Status::kInvalidArgument,
                      path + ": not a regular file (a key file is 32 bytes from cdpr keygen)");
  }
  if ((st.st_mode & 0137) != 0) {  // more open than 0640: group write/execute or anything for others
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return make_error(
        Status::kInvalidArgument,
        path + ": mode " + mode + " lets others read or change the key (at most 0640: chmod 600 " + path + ")");
  }
  if (st.st_size != static_cast<off_t>(kKeyBytes)) {
    ::close(fd);
    return make_error(Status::kInvalidArgument, path + ": " + std::to_string(static_cast<long long>(st.st_size)) +
                                                    " bytes; a key file holds exactly 32 (cdpr keygen --out FILE)");
  }
  Key key;
  const ssize_t got = ::read(fd, key.bytes.data(), key.bytes.size());
  ::close(fd);
  if (got != static_cast<ssize_t>(kKeyBytes))
    return make_error(Status::kInvalidArgument, path + ": cannot read 32 bytes");
  key.id = key_id(key.bytes);
  return key;
}

Layout command_layout(const std::uint8_t* b, int size) {
  // command_t's wire layout: fingerprint (8), utime (8), command (1), goal (6 x 8), law and shaper
  // (int32 length including the NUL, then the bytes), T, alpha, sender, counter, nonce (8 each),
  // mac_length (1), mac (32).
  Layout l;
  if (!b || size < 8 + 8 + 1 + 48) return l;
  int pos = 8 + 8 + 1 + 48;
  for (int s = 0; s < 2; ++s) {
    if (size - pos < 4) return l;
    const std::int32_t len = read_be32(b + pos);
    pos += 4;
    if (len < 1 || len > size - pos) return l;
    pos += len;
  }
  l.sender = pos + 16;
  l.counter = l.sender + 8;
  l.nonce = l.counter + 8;
  l.mac_length = l.nonce + 8;
  l.mac = l.mac_length + 1;
  l.end = l.mac + static_cast<int>(kMacBytes);
  l.ok = true;
  return l;
}

bool compute_mac(const Key& key, const std::string& channel, const std::uint8_t* data, int size,
                 std::uint8_t mac[kMacBytes]) {
  const Layout l = command_layout(data, size);
  if (!l.ok || l.end != size || size > kMaxCommandBytes) return false;
  std::uint8_t copy[kMaxCommandBytes];
  std::memcpy(copy, data, static_cast<std::size_t>(size));
  std::memset(copy + l.mac, 0, kMacBytes);
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.bytes.data(), key.bytes.size(), kMacBytes);
  const std::uint8_t n = static_cast<std::uint8_t>(channel.size() > 255 ? 255 : channel.size());
  crypto_generichash_update(&st, &n, 1);  // the channel's length first: no ambiguity where it ends
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(channel.data()), n);
  crypto_generichash_update(&st, copy, static_cast<unsigned long long>(size));
  crypto_generichash_final(&st, mac, kMacBytes);
  sodium_memzero(copy, sizeof copy);
  return true;
}

std::vector<std::uint8_t> sign(const Key& key, const std::string& channel, std::int64_t counter, std::int64_t nonce,
                               cdpr::command_t& cmd) {
  cmd.sender = key.id;
  cmd.counter = counter;
  cmd.nonce = nonce;
  cmd.mac_length = static_cast<std::int8_t>(kMacBytes);
  std::memset(cmd.mac, 0, sizeof cmd.mac);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(cmd.getEncodedSize()));
  cmd.encode(buf.data(), 0, static_cast<int>(buf.size()));
  std::uint8_t mac[kMacBytes];
  if (!compute_mac(key, channel, buf.data(), static_cast<int>(buf.size()), mac)) return {};  // too long a law/shaper
  std::memcpy(cmd.mac, mac, kMacBytes);
  std::memcpy(buf.data() + command_layout(buf.data(), static_cast<int>(buf.size())).mac, mac, kMacBytes);
  return buf;
}

const char* check_name(Check c) {
  switch (c) {
    case Check::kOk:
      return "ok";
    case Check::kOversized:
      return "oversized datagram";
    case Check::kMalformed:
      return "malformed";
    case Check::kUnknownSender:
      return "unknown sender";
    case Check::kTruncatedMac:
      return "truncated MAC";
    case Check::kBadMac:
      return "bad MAC";
    case Check::kWrongChannel:
      return "wrong channel prefix";
    case Check::kStaleNonce:
      return "stale nonce";
    case Check::kReplayedCounter:
      return "replayed counter";
  }
  return "?";
}

std::string other_prefix_channel(const std::string& channel) {
  static const std::string sim = "CDPR_SIM_", hw = "CDPR_";
  if (channel.compare(0, sim.size(), sim) == 0) return hw + channel.substr(sim.size());
  if (channel.compare(0, hw.size(), hw) == 0) return sim + channel.substr(hw.size());
  return "";
}

Verifier::Verifier(std::string channel) : channel_(std::move(channel)), other_channel_(other_prefix_channel(channel_)) {
  init();
  rotate();
  rotate();  // both fresh: nothing from an earlier run can match either
}

Verifier::Verifier(std::string channel, std::int64_t first_nonce)
    : channel_(std::move(channel)), other_channel_(other_prefix_channel(channel_)) {
  init();
  current_ = first_nonce;
}

Error Verifier::add_key(const Key& key) {
  for (int k = 0; k < keys_; ++k)
    if (senders_[k].key.id == key.id) return make_error(Status::kInvalidArgument, "the same key twice");
  if (keys_ >= kMaxKeys)
    return make_error(Status::kCapacityExceeded, "at most " + std::to_string(kMaxKeys) + " command keys");
  senders_[keys_].key = key;
  ++keys_;
  return Error::ok();
}

void Verifier::rotate() {
  previous_ = current_;
  do {
    randombytes_buf(&current_, sizeof current_);
  } while (current_ == 0 || current_ == previous_);
  for (int k = 0; k < keys_; ++k) {
    Sender& s = senders_[k];
    s.last_previous = s.last_current;
    s.seen_previous = s.seen_current;
    s.seen_current = false;
  }
}

Check Verifier::verify(const void* data, int size) {
  const Check c = check(static_cast<const std::uint8_t*>(data), size);
  counts_[static_cast<int>(c)].fetch_add(1, std::memory_order_relaxed);
  return c;
}

Check Verifier::check(const std::uint8_t* b, int size) {
  if (size > kMaxCommandBytes) return Check::kOversized;
  const Layout l = command_layout(b, size);
  if (!l.ok || size < l.mac_length || read_be64(b) != cdpr::command_t::getHash()) return Check::kMalformed;
  const std::int64_t sender = read_be64(b + l.sender);
  Sender* s = nullptr;
  for (int k = 0; k < keys_ && !s; ++k)
    if (senders_[k].key.id == sender && sender != 0) s = &senders_[k];
  if (!s) return Check::kUnknownSender;
  if (size < l.end || static_cast<std::int8_t>(b[l.mac_length]) != static_cast<std::int8_t>(kMacBytes))
    return Check::kTruncatedMac;
  if (size > l.end) return Check::kMalformed;  // bytes after the MAC
  std::uint8_t mac[kMacBytes];
  if (!compute_mac(s->key, channel_, b, size, mac)) return Check::kMalformed;
  if (crypto_verify_32(mac, b + l.mac) != 0) {
    if (!other_channel_.empty() && compute_mac(s->key, other_channel_, b, size, mac) &&
        crypto_verify_32(mac, b + l.mac) == 0)
      return Check::kWrongChannel;
    return Check::kBadMac;
  }
  const std::int64_t nonce = read_be64(b + l.nonce), counter = read_be64(b + l.counter);
  const bool current = nonce == current_;
  if (!current && nonce != previous_) return Check::kStaleNonce;
  std::int64_t& last = current ? s->last_current : s->last_previous;
  bool& seen = current ? s->seen_current : s->seen_previous;
  if (seen && counter <= last) return Check::kReplayedCounter;
  last = counter;
  seen = true;
  return Check::kOk;
}

}  // namespace cdpr::host::auth
