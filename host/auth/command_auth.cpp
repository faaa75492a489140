#include "cdpr/host/auth/command_auth.hpp"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cdpr/host/io/bounded_file.hpp"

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

bool valid_operator_name(const std::string& name) {
  if (name.empty() || name.size() > 32) return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-')) return false;
  return true;
}

Result<Key> write_new_key(const std::string& path, const std::string& name) {
  if (!init()) return make_error(Status::kInvalidArgument, "libsodium could not start (no random source?)");
  if (!valid_operator_name(name))
    return make_error(Status::kInvalidArgument,
                      "--name '" + name + "': an operator's name is 1-32 letters, digits, '_', '.' or '-'");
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
  key.name = name;
  const std::string text = "# cdpr operator key of " + name +
                           ": keep it secret (mode 0600, owned by you). cdpr-command --key FILE\n" +
                           "cdpr-operator-key " + name + " " + hex(key.bytes.data(), key.bytes.size()) + "\n";
  bool ok = ::fchmod(fd, 0600) == 0;  // whatever the umask left
  ok = ok && ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ok = ok && ::fsync(fd) == 0;
  const std::string why = errno_text();
  ::close(fd);
  if (!ok) {
    ::unlink(path.c_str());
    return make_error(Status::kInvalidArgument, path + ": cannot write the key: " + why);
  }
  return key;
}

std::string default_key_name(const std::string& path) {
  std::string s = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  if (s.size() > 4 && s.compare(s.size() - 4, 4, ".key") == 0) s.resize(s.size() - 4);
  std::string out;
  for (const char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' ? c : '_';
  if (out.size() > 32) out.resize(32);
  return out.empty() ? "key" : out;
}

namespace {

// "cdpr-operator-key NAME HEX" on the first line that is not a comment; false when not.
bool parse_named_key(const std::string& text, Key& key) {
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at) == std::string::npos ? text.size() : text.find('\n', at);
    const std::string line = text.substr(at, end - at);
    at = end + 1;
    if (line.empty() || line[0] == '#') continue;
    char tag[24] = {}, name[40] = {}, hexkey[72] = {};
    char extra = 0;
    if (std::sscanf(line.c_str(), "%23s %39s %71s %c", tag, name, hexkey, &extra) != 3) return false;
    std::size_t got = 0;
    if (std::string(tag) != "cdpr-operator-key" || !valid_operator_name(name) || std::strlen(hexkey) != 64 ||
        sodium_hex2bin(key.bytes.data(), key.bytes.size(), hexkey, 64, nullptr, &got, nullptr) != 0 ||
        got != key.bytes.size())
      return false;
    key.name = name;
    return true;
  }
  return false;
}

}  // namespace

Result<Key> load_key(const std::string& path) {
  if (!init()) return make_error(Status::kInvalidArgument, "libsodium could not start (no random source?)");
  auto bytes = read_bounded_file(path, FileRules::secret(1024), "a command key");
  if (!bytes.ok()) return bytes.error();
  Key key;
  if (bytes->size() == kKeyBytes && bytes->compare(0, 17, "cdpr-operator-key") != 0) {  // raw (earlier versions)
    std::memcpy(key.bytes.data(), bytes->data(), kKeyBytes);
    key.name = default_key_name(path);
  } else if (!parse_named_key(*bytes, key)) {
    return make_error(Status::kInvalidArgument,
                      path +
                          ": not a command key (\"cdpr-operator-key NAME HEX\" from cdpr keygen --out FILE --name "
                          "NAME, or 32 raw bytes)");
  }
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

bool compute_mac(const Key& key, const PublicKey& controller, const std::string& channel, const std::uint8_t* data,
                 int size, std::uint8_t mac[kMacBytes]) {
  const Layout l = command_layout(data, size);
  if (!l.ok || l.end != size || size > kMaxCommandBytes) return false;
  static const char kLabel[] = "cdpr-command-v3";
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.bytes.data(), key.bytes.size(), kMacBytes);
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(kLabel), sizeof kLabel - 1);
  crypto_generichash_update(&st, controller.data(), controller.size());  // the controller it is for
  const std::uint8_t n = static_cast<std::uint8_t>(channel.size() > 255 ? 255 : channel.size());
  crypto_generichash_update(&st, &n, 1);  // the channel's length first: no ambiguity where it ends
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(channel.data()), n);
  // The encoding with the MAC's bytes as zeros, without a copy: up to the MAC, zeros, the rest.
  static const std::uint8_t zeros[kMacBytes] = {};
  crypto_generichash_update(&st, data, static_cast<unsigned long long>(l.mac));
  crypto_generichash_update(&st, zeros, kMacBytes);
  crypto_generichash_final(&st, mac, kMacBytes);
  return true;
}

std::vector<std::uint8_t> sign(const Key& key, const PublicKey& controller, const std::string& channel,
                               std::int64_t counter, std::int64_t nonce, cdpr::command_t& cmd) {
  cmd.sender = key.id;
  cmd.counter = counter;
  cmd.nonce = nonce;
  cmd.mac_length = static_cast<std::int8_t>(kMacBytes);
  std::memset(cmd.mac, 0, sizeof cmd.mac);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(cmd.getEncodedSize()));
  cmd.encode(buf.data(), 0, static_cast<int>(buf.size()));
  std::uint8_t mac[kMacBytes];
  if (!compute_mac(key, controller, channel, buf.data(), static_cast<int>(buf.size()), mac))
    return {};  // too long a law/shaper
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
    case Check::kStaleNonce:
      return "stale nonce";
    case Check::kReplayedCounter:
      return "replayed counter";
  }
  return "?";
}

Verifier::Verifier(std::string channel, const PublicKey& controller)
    : channel_(std::move(channel)), controller_(controller) {
  init();
  rotate();
  rotate();  // both fresh: nothing from an earlier run can match either
}

Verifier::Verifier(std::string channel, const PublicKey& controller, std::int64_t first_nonce)
    : channel_(std::move(channel)), controller_(controller) {
  init();
  current_ = first_nonce;
}

Error Verifier::add_key(const Key& key) {
  for (int k = 0; k < keys_; ++k)
    if (senders_[k].key.id == key.id)
      return make_error(Status::kInvalidArgument,
                        "the same key twice (" + senders_[k].key.name + ", " + key.name + ")");
  if (keys_ >= kMaxKeys)
    return make_error(Status::kCapacityExceeded, "at most " + std::to_string(kMaxKeys) + " command keys");
  senders_[keys_] = Sender{};
  senders_[keys_].key = key;
  ++keys_;
  return Error::ok();
}

Error Verifier::set_keys(const std::vector<Key>& keys) {
  if (static_cast<int>(keys.size()) > kMaxKeys)
    return make_error(Status::kCapacityExceeded, "at most " + std::to_string(kMaxKeys) + " command keys");
  std::array<Sender, kMaxKeys> next{};
  for (std::size_t i = 0; i < keys.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (keys[j].id == keys[i].id)
        return make_error(Status::kInvalidArgument, "the same key twice (" + keys[j].name + ", " + keys[i].name + ")");
    next[i].key = keys[i];
    for (int k = 0; k < keys_; ++k)  // a sender that stays keeps its counter
      if (senders_[k].key.id == keys[i].id) {
        next[i].last = senders_[k].last;
        next[i].seen = senders_[k].seen;
      }
  }
  senders_ = next;
  keys_ = static_cast<int>(keys.size());
  return Error::ok();
}

void Verifier::rotate() {
  previous_ = current_;
  do {
    randombytes_buf(&current_, sizeof current_);
  } while (current_ == 0 || current_ == previous_);
}

std::int64_t Verifier::last_counter(std::int64_t sender) const {
  for (int k = 0; k < keys_; ++k)
    if (senders_[k].key.id == sender) return senders_[k].seen ? senders_[k].last : 0;
  return 0;
}

Check Verifier::verify(const void* data, int size, const Key** who) {
  return verify_on(channel_, data, size, who);
}

Check Verifier::verify_on(const std::string& channel, const void* data, int size, const Key** who) {
  if (who) *who = nullptr;
  const Check c = check(channel, static_cast<const std::uint8_t*>(data), size, who);
  counts_[static_cast<int>(c)].fetch_add(1, std::memory_order_relaxed);
  return c;
}

Check Verifier::check(const std::string& channel, const std::uint8_t* b, int size, const Key** who) {
  if (size > kMaxCommandBytes) return Check::kOversized;
  const Layout l = command_layout(b, size);
  if (!l.ok || size < l.mac_length || read_be64(b) != cdpr::command_t::getHash()) return Check::kMalformed;
  const std::int64_t sender = read_be64(b + l.sender);
  Sender* s = nullptr;
  for (int k = 0; k < keys_ && !s; ++k)
    if (senders_[k].key.id == sender && sender != 0) s = &senders_[k];
  if (!s) return Check::kUnknownSender;
  if (who) *who = &s->key;
  if (size < l.end || static_cast<std::int8_t>(b[l.mac_length]) != static_cast<std::int8_t>(kMacBytes))
    return Check::kTruncatedMac;
  if (size > l.end) return Check::kMalformed;  // bytes after the MAC
  // The public fields first (no cryptography): a replay or another program's command costs nothing more.
  const std::int64_t nonce = read_be64(b + l.nonce), counter = read_be64(b + l.counter);
  if (nonce == 0 || (nonce != current_ && nonce != previous_)) return Check::kStaleNonce;
  if (s->seen && counter <= s->last) return Check::kReplayedCounter;
  std::uint8_t mac[kMacBytes];
  if (!compute_mac(s->key, controller_, channel, b, size, mac)) return Check::kMalformed;
  if (crypto_verify_32(mac, b + l.mac) != 0) return Check::kBadMac;  // one MAC, constant time
  s->last = counter;
  s->seen = true;
  return Check::kOk;
}

}  // namespace cdpr::host::auth
